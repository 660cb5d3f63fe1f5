//! Tests of `fusemap_pipeline::room_job::radar_layer` (src/room_job/radar_layer.rs).

use fusemap_core::Pose;
use fusemap_core::plugin::VoxelGrid;
use fusemap_pipeline::room_job::config::RadarConfig;
use fusemap_pipeline::room_job::radar_layer::*;
use nalgebra::Point3;

/// The default 120-degree cone: 3 m out at 50 degrees off the boresight is in, at 70
/// degrees out, as is anything behind, nearer than 0.3 m or beyond the range.
#[test]
fn the_beam_is_a_cone_ahead_of_the_radar() {
    let cfg = RadarConfig::default();
    let at = |deg: f64, r: f64| {
        let (s, c) = deg.to_radians().sin_cos();
        Point3::new(r * c, r * s, 0.0)
    };
    assert!(in_beam(&at(50.0, 3.0), &cfg));
    assert!(!in_beam(&at(70.0, 3.0), &cfg));
    assert!(!in_beam(&at(180.0, 3.0), &cfg));
    assert!(!in_beam(&at(0.0, 0.2), &cfg));
    assert!(!in_beam(&at(0.0, cfg.max_range_m + 0.1), &cfg));
    let narrow = RadarConfig {
        fov_deg: 60.0,
        ..RadarConfig::default()
    };
    assert!(!in_beam(&at(40.0, 3.0), &narrow) && in_beam(&at(20.0, 3.0), &narrow));
}

/// Two points in the grid, one in the beam and one nearer than its 0.3 m: the voxels near
/// the first are exactly those a brute-force search over the grid puts within the radius
/// (plus the millimetre margin), and the second adds none.
#[test]
fn the_shell_holds_the_voxels_a_point_can_reach() {
    let cfg = RadarConfig::default();
    let grid = VoxelGrid {
        origin: Point3::new(0.1, -0.3, -0.3),
        voxel: 0.04,
        dims: [35, 15, 15],
    };
    let ahead = [1.333f32, 0.021, -0.05];
    let points = [ahead, [0.2, 0.0, 0.0]];
    let near = voxels_near(&points, &Pose::identity(), &grid, 0.07, &cfg);
    let q = Point3::from(ahead.map(f64::from));
    let want: Vec<usize> = (0..grid.voxel_count().unwrap())
        .filter(|&i| (grid.centre_at(i) - q).norm() <= 0.071)
        .collect();
    assert!(want.len() > 20, "{}", want.len());
    assert_eq!(near, want);
}
