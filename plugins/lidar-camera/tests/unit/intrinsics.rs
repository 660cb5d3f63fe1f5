//! Tests of `fusemap_lidar_camera::intrinsics` (src/intrinsics.rs).

use fusemap_core::Pose;
use fusemap_core::camera::CameraModel;
use fusemap_lidar_camera::intrinsics::*;
use nalgebra::{Point2, Point3, Translation3, UnitQuaternion};
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

/// 16 synthetic views of the 8 x 6 inner corners of a 30 mm board at 0.6-1.1 m, with
/// 0.1 px noise, from a camera with the `chessboard` dataset's intrinsics and distortion.
#[test]
fn synthetic_views_give_back_the_intrinsics() {
    let truth = CameraModel {
        width: 640,
        height: 480,
        fx: 600.0,
        fy: 598.0,
        cx: 321.7,
        cy: 238.2,
        distortion: [-0.21, 0.09, 0.0011, -0.0007, -0.02],
    };
    let target: Vec<Point2<f64>> = (0..6)
        .flat_map(|j| {
            (0..8).map(move |i| Point2::new(0.03 * i as f64 - 0.105, 0.03 * j as f64 - 0.075))
        })
        .collect();
    let mut rng = rand::rngs::StdRng::seed_from_u64(4);
    let noise = Normal::new(0.0, 0.1).unwrap();
    let views: Vec<View> = (0..16)
        .map(|v| {
            let a = v as f64;
            let pose = Pose::from_parts(
                Translation3::new(
                    0.2 * (a * 1.3).sin(),
                    0.14 * (a * 0.7).cos(),
                    0.6 + 0.03 * a,
                ),
                UnitQuaternion::from_euler_angles(
                    0.6 * (a * 0.9).sin(),
                    0.6 * (a * 1.7).cos(),
                    0.3 * (a * 0.5).sin(),
                ),
            );
            let image = target
                .iter()
                .map(|t| {
                    let px = truth.project(&(pose * Point3::new(t.x, t.y, 0.0))).unwrap();
                    Point2::new(px.x + noise.sample(&mut rng), px.y + noise.sample(&mut rng))
                })
                .collect();
            View {
                target: target.clone(),
                image,
            }
        })
        .collect();
    let c = calibrate(&views, 640, 480).unwrap();
    let k = c.camera;
    let got = [
        k.fx,
        k.fy,
        k.cx,
        k.cy,
        k.distortion[0],
        k.distortion[1],
        k.distortion[2],
        k.distortion[3],
        k.distortion[4],
    ];
    let want = [
        600.0, 598.0, 321.7, 238.2, -0.21, 0.09, 0.0011, -0.0007, -0.02,
    ];
    println!("{k:?} rms {:.3}, sd {:?}", c.rms, c.std_dev);
    // Focal lengths within 0.5 %; every parameter within 3 standard deviations of the
    // estimate's noise-driven uncertainty (the principal point trades off against the
    // tangential terms: its standard deviation is 1.8 px here).
    assert!((k.fx / 600.0 - 1.0).abs() < 0.005 && (k.fy / 598.0 - 1.0).abs() < 0.005);
    for i in 0..9 {
        assert!(
            (got[i] - want[i]).abs() < 3.0 * c.std_dev[i],
            "parameter {i}: {} vs {} (sd {})",
            got[i],
            want[i],
            c.std_dev[i]
        );
    }
    // 0.1 px noise on 2 coordinates: RMS of the residual near 0.1 * sqrt(2).
    assert!(c.rms < 0.3 && c.view_rms.len() == 16);
    assert!(calibrate(&views[..2], 640, 480).is_err());
}
