//! Tests of `fusemap_core::camera` (src/camera.rs).

use fusemap_core::camera::*;
use nalgebra::Point3;

fn cam() -> CameraModel {
    CameraModel {
        width: 2048,
        height: 1536,
        fx: 1800.0,
        fy: 1790.0,
        cx: 1020.0,
        cy: 770.0,
        distortion: [-0.12, 0.05, 0.001, -0.0005, 0.0],
    }
}

#[test]
fn principal_ray_lands_on_the_principal_point() {
    let uv = cam().project(&Point3::new(0.0, 0.0, 3.0)).unwrap();
    assert_eq!((uv.x, uv.y), (1020.0, 770.0));
    assert!(cam().project(&Point3::new(0.0, 0.0, -1.0)).is_none());
}

#[test]
fn hand_computed_distortion_and_inverse() {
    // x = 0.2, y = 0.1: r2 = 0.05, radial = 1 - 0.006 + 0.000125 = 0.994125,
    // x' = 0.198825 + 2(0.001)(0.02) - 0.0005(0.05 + 0.08) = 0.1988.
    let c = cam();
    let (xd, _) = c.distort(0.2, 0.1);
    assert!((xd - 0.198_8).abs() < 1e-12);
    let uv = c.project(&Point3::new(0.4, 0.2, 2.0)).unwrap();
    let (x, y) = c.unproject(&uv);
    assert!((x - 0.2).abs() < 1e-9 && (y - 0.1).abs() < 1e-9);
}
