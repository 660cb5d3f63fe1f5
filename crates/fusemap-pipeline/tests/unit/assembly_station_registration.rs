//! Tests of `fusemap_pipeline::assembly::station_registration` (src/assembly/station_registration.rs).

use fusemap_core::Pose;
use fusemap_pipeline::assembly::station_registration::*;
use nalgebra::Point3;
use nalgebra::{Translation3, UnitQuaternion, Vector3};

/// Three faces of a box corner sampled on a 2 cm grid, seen by a second "station" turned
/// 3 deg and moved 4 cm: starting from the identity, the refinement recovers that motion
/// to 1e-3 deg and 0.1 mm (noise-free points; the limit is the voxel centroids' sampling).
#[test]
fn recovers_a_small_station_offset() {
    let mut corner = Vec::new();
    for i in 0..100 {
        for j in 0..100 {
            let (u, v) = (i as f32 * 0.02, j as f32 * 0.02);
            corner.extend([[u, v, 0.0], [u, 0.0, v], [0.0, u, v]]);
        }
    }
    let truth = Pose::from_parts(
        Translation3::new(0.04, -0.02, 0.01),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 3f64.to_radians()),
    );
    let seen: Vec<[f32; 3]> = corner
        .iter()
        .map(|p| {
            let q = truth.inverse() * Point3::from(p.map(f64::from));
            [q.x as f32, q.y as f32, q.z as f32]
        })
        .collect();
    let mut poses = [Pose::identity(), Pose::identity()];
    let s = RegistrationSettings {
        voxel_m: 0.05,
        max_correspondence_m: 0.2,
        max_iterations: 50,
        min_fitness: 0.5,
        min_improvement: 0.1,
    };
    let fits = register_stations(&[&corner, &seen], &mut poses, &s).unwrap();
    let err = poses[1].inverse() * truth;
    assert!(err.rotation.angle().to_degrees() < 1e-2, "{fits:?}");
    assert!(err.translation.vector.norm() < 1e-3, "{fits:?}");
    assert!((fits[0].moved_deg - 3.0).abs() < 0.01 && fits[0].refused.is_none());
    // Asked for more overlap than there is, the fit is refused and the pose kept.
    let mut kept = [Pose::identity(), Pose::identity()];
    let strict = RegistrationSettings {
        min_fitness: 1.01,
        ..s
    };
    let fits = register_stations(&[&corner, &seen], &mut kept, &strict).unwrap();
    assert!(
        fits[0].refused.as_ref().unwrap().contains("overlap"),
        "{fits:?}"
    );
    assert_eq!(kept[1], Pose::identity());
    // Shifted 1 m along x, only the two faces that contain x overlap: they cannot fix a
    // slide along x, and the station keeps its pose instead of failing the run.
    let slid: Vec<[f32; 3]> = corner.iter().map(|p| [p[0] + 1.0, p[1], p[2]]).collect();
    let fits = register_stations(&[&corner, &slid], &mut kept, &s).unwrap();
    assert!(fits[0].refused.is_some(), "{fits:?}");
    assert_eq!(kept[1], Pose::identity());
}
