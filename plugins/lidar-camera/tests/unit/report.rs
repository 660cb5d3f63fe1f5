//! Tests of `fusemap_lidar_camera::report` (src/report.rs).

use fusemap_lidar_camera::Pair;
use fusemap_lidar_camera::report::*;
use nalgebra::{Point2, Point3};

#[test]
fn means_of_absolute_errors() {
    let pairs = [
        Pair {
            point: Point3::new(1.0, 0.0, 0.0),
            pixel: Point2::new(10.0, 20.0),
        },
        Pair {
            point: Point3::new(2.0, 0.0, 0.0),
            pixel: Point2::new(10.0, 20.0),
        },
        Pair {
            point: Point3::new(-1.0, 0.0, 0.0),
            pixel: Point2::new(0.0, 0.0),
        },
    ];
    let r = reprojection(&pairs, |p| {
        (p.x > 0.0).then(|| Point2::new(10.0 + p.x, 20.0 - 2.0 * p.x))
    });
    assert_eq!(r.behind, 1);
    assert!((r.mean_abs_u - 1.5).abs() < 1e-12 && (r.mean_abs_v - 3.0).abs() < 1e-12);
}
