//! The first extrinsic on `room-small`'s geometry: 24 LiDAR points of station 0's scan, their
//! pixels in the RGB camera from the true extrinsic plus 0.5 px noise (a careful manual
//! pick), PnP started from the dataset's perturbed initial guess.

use fusemap_core::Pose;
use fusemap_lidar_camera::Pair;
use fusemap_lidar_camera::dlt::dlt;
use fusemap_lidar_camera::pnp::{Ransac, pnp};
use fusemap_lidar_camera::report::reprojection;
use nalgebra::{Point2, Point3};
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use std::path::Path;

fn pose_of(t: &toml::Table, key: &str) -> Pose {
    let rec: fusemap_core::PoseRecord = t[key].clone().try_into().unwrap();
    rec.to_pose().unwrap()
}

/// PnP lands within 0.2 deg and 1 cm of the true extrinsic and reprojects 24 independent
/// check points to under 1.5 px mean |U| and |V| (the pick noise is 0.5 px); the DLT from the
/// same pairs, which fits the intrinsics too, is reported beside it.
#[test]
fn pnp_recovers_the_rgb_extrinsic_from_picked_pairs() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../datasets/room-small");
    let camera =
        fusemap_io::camera_yaml::read_camera_yaml(&root.join("rgb/intrinsics.yaml")).unwrap();
    let truth: toml::Table = std::fs::read_to_string(root.join("truth/extrinsics.toml"))
        .unwrap()
        .parse()
        .unwrap();
    let t_cam_lidar = pose_of(&truth, "T_camera_lidar");
    let manifest = fusemap_io::manifest::read_manifest(&root.join("dataset.toml")).unwrap();
    let rgb = manifest.sensors.iter().find(|s| s.name == "rgb").unwrap();
    let lidar = manifest.sensors.iter().find(|s| s.name == "lidar").unwrap();
    let guess = lidar.extrinsic.unwrap().to_pose().unwrap();
    let initial = rgb.initial_guess.unwrap().to_pose().unwrap().inverse() * guess;
    let cloud = fusemap_io::pcd::read_pcd(&root.join("lidar/scan_000.pcd")).unwrap();
    let mut rng = rand::rngs::StdRng::seed_from_u64(3);
    let noise = Normal::new(0.0, 0.5).unwrap();
    let visible: Vec<(Point3<f64>, Point2<f64>)> = cloud
        .positions()
        .iter()
        .map(|p| Point3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2])))
        .filter_map(|x| {
            let px = camera.project(&(t_cam_lidar * x))?;
            camera.contains(&px).then_some((x, px))
        })
        .collect();
    assert!(visible.len() > 100);
    let step = visible.len() / 48;
    let pairs: Vec<Pair> = visible
        .iter()
        .step_by(step)
        .take(48)
        .map(|&(x, px)| Pair {
            point: x,
            pixel: Point2::new(px.x + noise.sample(&mut rng), px.y + noise.sample(&mut rng)),
        })
        .collect();
    let (fit, check) = pairs.split_at(24);
    let p = pnp(&camera, fit, Some(initial), Ransac::default()).unwrap();
    let angle = p.pose.rotation.angle_to(&t_cam_lidar.rotation).to_degrees();
    let dt = (p.pose.translation.vector - t_cam_lidar.translation.vector).norm();
    let start = initial
        .rotation
        .angle_to(&t_cam_lidar.rotation)
        .to_degrees();
    let r = reprojection(check, |x| camera.project(&(p.pose * x)));
    let d = dlt(fit).unwrap();
    let rd = reprojection(check, |x| d.project(x));
    println!(
        "initial {start:.2} deg; PnP {angle:.3} deg {:.1} mm, U {:.2} V {:.2} px; DLT U {:.2} V {:.2} px",
        dt * 1e3,
        r.mean_abs_u,
        r.mean_abs_v,
        rd.mean_abs_u,
        rd.mean_abs_v
    );
    assert!(angle < 0.2 && dt < 0.01, "{angle} deg, {dt} m");
    assert!(r.mean_abs_u < 1.5 && r.mean_abs_v < 1.5);
}
