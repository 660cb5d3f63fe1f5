//! Tests of `fusemap_lidar_camera::pnp` (src/pnp.rs).

use crate::dlt::{pairs, truth};
use fusemap_core::camera::CameraModel;
use fusemap_lidar_camera::dlt::dlt;
use fusemap_lidar_camera::pnp::*;

fn camera() -> CameraModel {
    let (k, _) = truth();
    CameraModel {
        width: 1280,
        height: 720,
        fx: k[(0, 0)],
        fy: k[(1, 1)],
        cx: k[(0, 2)],
        cy: k[(1, 2)],
        distortion: [0.0; 5],
    }
}

/// 24 pairs with 0.5 px noise and 4 gross outliers: RANSAC finds the 20 good ones and the
/// refined pose is within 0.1 deg and 1 cm (the noise over 24 points at 2-8 m moves a
/// least-squares pose by about 0.02 deg and 3 mm).
#[test]
fn ransac_pnp_ignores_wrong_pairs() {
    let (_, pose) = truth();
    let mut p = pairs(24, 0.5, 3);
    for q in &mut p[..4] {
        q.pixel.x += 80.0;
    }
    let fit = pnp(&camera(), &p, None, Ransac::default()).unwrap();
    assert_eq!(fit.inliers.iter().filter(|&&b| b).count(), 20);
    assert!(!fit.inliers[0]);
    let angle = fit.pose.rotation.angle_to(&pose.rotation).to_degrees();
    let dt = (fit.pose.translation.vector - pose.translation.vector).norm();
    assert!(angle < 0.1 && dt < 0.01, "{angle} deg, {dt} m");
    assert!(pnp(&camera(), &p[..5], None, Ransac::default()).is_err());
}

/// On 24 pairs with 1 px noise, the DLT (which also fits the 5 intrinsics) reprojects check
/// points worse than PnP with the known intrinsics, as seed 002 reports; both errors stay
/// at the pixel-noise scale.
#[test]
fn dlt_alone_is_worse_than_pnp_with_known_intrinsics() {
    use fusemap_lidar_camera::report::reprojection;
    let fit_pairs = pairs(24, 1.0, 4);
    let check = pairs(24, 0.0, 5);
    let d = dlt(&fit_pairs).unwrap();
    let p = pnp(&camera(), &fit_pairs, None, Ransac::default()).unwrap();
    let rd = reprojection(&check, |x| d.project(x));
    let rp = reprojection(&check, |x| camera().project(&(p.pose * x)));
    println!(
        "DLT: U {:.2} V {:.2} px; PnP: U {:.2} V {:.2} px",
        rd.mean_abs_u, rd.mean_abs_v, rp.mean_abs_u, rp.mean_abs_v
    );
    assert!(rp.rms < rd.rms && rd.rms < 3.0 && rp.rms < 1.0);
}
