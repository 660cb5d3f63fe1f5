//! Tests of `fusemap_radar_imager::grid` (src/grid.rs).

use fusemap_core::radar::SarCapture;
use fusemap_core::radar::{Aperture, CubeLayout, RadarCube};
use fusemap_radar_imager::grid::*;
use nalgebra::Point3;
use num_complex::Complex32;

fn capture(array: fusemap_core::radar::ArrayGeometry, positions: usize) -> SarCapture {
    let chirp = crate::range::chirp();
    let (tx, rx) = (array.tx.len(), array.rx.len());
    let layout = CubeLayout::Scan {
        positions,
        tx,
        rx,
        samples: 256,
    };
    SarCapture {
        chirp,
        array,
        aperture: Aperture {
            positions: (0..positions)
                .map(|k| Point3::new(0.0, 0.002 * k as f64, 0.0))
                .collect(),
        },
        cube: RadarCube::new(
            layout,
            vec![Complex32::new(0.0, 0.0); positions * tx * rx * 256],
        )
        .unwrap(),
    }
}

#[test]
fn the_default_grid_spans_resolved_axes_and_fits_its_budget() {
    // Planar: a 0.4 m rail along y and the 8.5 mm vertical array.
    let planar = default_grid(&capture(
        fusemap_sim::radar::arrays::iwr6843isk_vertical(),
        200,
    ));
    let n = planar.voxel_count().unwrap();
    assert!(n <= MAX_DEFAULT_VOXELS && n > MAX_DEFAULT_VOXELS / 2, "{n}");
    assert!(planar.voxel >= 0.0188 / 2.0 - 1e-4, "{}", planar.voxel);
    assert_eq!(planar.origin.x, 0.3);
    let far = planar.origin.x + (planar.dims[0] - 1) as f64 * planar.voxel;
    assert!(far > 4.9 && far <= 5.0, "{far}");
    assert!(planar.origin.y < -2.9 && planar.dims[2] > 1);
    // Linear along y only (the azimuth array at one height): one z slice.
    let linear = default_grid(&capture(
        fusemap_sim::radar::arrays::iwr6843isk_azimuth(),
        50,
    ));
    assert_eq!(linear.dims[2], 1);
    assert!(
        (linear.origin.z + 0.00121).abs() < 1e-4,
        "{}",
        linear.origin.z
    );
}
