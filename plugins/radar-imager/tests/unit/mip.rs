//! Tests of `fusemap_radar_imager::mip` (src/mip.rs).

use fusemap_core::plugin::RadarVolume;
use fusemap_core::plugin::VoxelGrid;
use fusemap_radar_imager::mip::*;
use nalgebra::Point3;
use num_complex::Complex32;

#[test]
fn projections_keep_the_maximum_and_put_it_where_it_is() {
    let grid = VoxelGrid {
        origin: Point3::new(1.0, -0.5, 0.0),
        voxel: 0.1,
        dims: [4, 3, 2],
    };
    let mut data = vec![Complex32::new(0.1, 0.0); 24];
    let (i, j, k) = (3, 2, 1);
    data[(k * 3 + j) * 4 + i] = Complex32::new(0.0, 2.0);
    let v = RadarVolume::new(grid, data).unwrap();
    let xy = project(&v, Plane::Xy);
    assert_eq!((xy.width, xy.height), (4, 3));
    assert_eq!(xy.db[3], 0.0); // top row is the largest y
    assert!((xy.db[0] - 20.0 * (0.1f32 / 2.0).log10()).abs() < 1e-4);
    let yz = project(&v, Plane::Yz);
    assert_eq!(yz.db[2], 0.0);
    let img = render(&xy, 40.0).unwrap();
    assert!(img.width() > 4 * 16 && img.height() > 3 * 16);
}
