//! Tests of `fusemap_radar_imager::detect` (src/detect.rs).

use fusemap_core::plugin::RadarVolume;
use fusemap_core::plugin::VoxelGrid;
use fusemap_radar_imager::cfar::Threshold;
use fusemap_radar_imager::detect::*;
use nalgebra::Point3;
use num_complex::Complex32;

#[test]
fn a_blob_in_noise_is_found_at_its_sub_voxel_centre() {
    let grid = VoxelGrid {
        origin: Point3::origin(),
        voxel: 0.01,
        dims: [30, 30, 5],
    };
    let centre = Point3::new(0.1234, 0.2043, 0.02);
    let mut seed = 1u32;
    let data = (0..30 * 30 * 5)
        .map(|n| {
            let p = grid.centre(n % 30, (n / 30) % 30, n / 900);
            seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            let noise = (seed >> 8) as f32 / (1 << 24) as f32 * 0.1;
            let blob = (-(p - centre).norm_squared() / (2.0 * 0.01f64.powi(2))).exp() as f32;
            Complex32::new(blob * 10.0 + noise, 0.0)
        })
        .collect();
    let v = RadarVolume::new(grid, data).unwrap();
    for t in [
        Threshold::default(),
        Threshold::OrderedStatistic {
            guard: 2,
            train: 3,
            scale_db: 13.0,
        },
        Threshold::Dynamic {
            below_peak_db: 20.0,
        },
    ] {
        let cloud = detect(&v, t, 10).unwrap();
        assert_eq!(cloud.len(), 1, "{t:?}");
        let p = cloud.positions()[0];
        let d = Point3::new(p[0] as f64, p[1] as f64, p[2] as f64) - centre;
        assert!(d.norm() < 0.002, "{t:?}: {d:?}");
    }
}
