//! Tests of `fusemap_pipeline::room_job::truth_check` (src/room_job/truth_check.rs).

use fusemap_pipeline::room_job::truth_check::*;
use fusemap_sim::geometry::Triangle;
use nalgebra::Point3;

#[test]
fn closest_points_on_a_triangle() {
    let t = Triangle {
        v: [
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
        ],
        material: 1,
        object: 0,
    };
    let cases = [
        ([0.2, 0.2, 0.5], [0.2, 0.2, 0.0]),
        ([-1.0, -1.0, 0.0], [0.0, 0.0, 0.0]),
        ([2.0, 0.0, 1.0], [1.0, 0.0, 0.0]),
        ([0.5, -2.0, 0.0], [0.5, 0.0, 0.0]),
        ([1.0, 1.0, 0.0], [0.5, 0.5, 0.0]),
        ([-3.0, 0.5, 0.0], [0.0, 0.5, 0.0]),
    ];
    for (p, want) in cases {
        let got = closest_on_triangle(&Point3::from(p), &t);
        assert!((got - Point3::from(want)).norm() < 1e-12, "{p:?} -> {got}");
    }
}
