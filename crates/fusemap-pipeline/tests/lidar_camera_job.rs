//! The LiDAR-camera edge calibration job on the bundled `room-small` dataset, for its RGB
//! camera and for its multispectral camera (whose edges come from the pseudo-panchromatic
//! image), against the dataset's true sensor mounts.

use fusemap_pipeline::lidar_camera_job::{LidarCameraJob, calibrate_lidar_camera};
use std::path::Path;

/// Both cameras start from the dataset's initial guess (RGB 2.7 deg and 79 mm off, the
/// multispectral camera 1.2 deg and 11 mm) and the fit brings the rotation within 0.4 deg of
/// the true mount (measured 0.14 and 0.15 deg). With LiDAR noise of 2 cm and the room's walls
/// 2-4 m away, translation is the weak direction (a 3 cm shift at 3 m moves an edge by about
/// 0.6 deg): the RGB camera ends 8 mm off, the multispectral one, which sees fewer edges
/// (the floor line at station 0, two wall corners at station 1), 34 mm. What the check pairs
/// see is the sum: 24 true scan points reproject closer after the fit than before (RGB
/// 29.7 to 0.4 px RMS, multispectral 8.0 to 3.0 px).
#[test]
fn edges_calibrate_the_rgb_and_the_multispectral_camera() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../datasets/room-small");
    for camera in ["rgb", "multispectral"] {
        let dir = tempfile::tempdir().unwrap();
        let job = LidarCameraJob {
            camera: camera.into(),
            ..LidarCameraJob::default()
        };
        let m = calibrate_lidar_camera(&root, &job, dir.path()).unwrap();
        let (before, after) = (m.initial_error.unwrap(), m.refined_error.unwrap());
        let (check_before, check_after) = (m.check_initial.unwrap(), m.check_refined.unwrap());
        println!(
            "{camera}: {before:?} -> {after:?}, check {:.1} -> {:.1} px",
            check_before.rms, check_after.rms
        );
        assert!(
            after.rotation_deg < 0.4 && after.rotation_deg < before.rotation_deg / 2.0,
            "{camera}: {before:?} -> {after:?}"
        );
        assert!(
            check_after.rms < check_before.rms,
            "{camera}: {} -> {} px",
            check_before.rms,
            check_after.rms
        );
        assert!(m.scenes.iter().all(|s| s.image_edge_pixels > 0));
        assert!(dir.path().join("extrinsic.toml").is_file());
    }
}

/// A capture's own camera model (`rgb_intrinsics`) is the one its scene is fitted with: with
/// the sensor's model made wrong (focal length 5 % long) and each capture given the true one,
/// the fit is the same as on the dataset itself; a capture whose model's size is not its
/// image's is refused, naming the image.
#[test]
fn each_capture_is_fitted_with_its_own_camera() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../datasets/room-small");
    let job = LidarCameraJob::default();
    let reference =
        calibrate_lidar_camera(&root, &job, tempfile::tempdir().unwrap().path()).unwrap();

    let dir = tempfile::tempdir().unwrap();
    let copy = dir.path();
    let mut m = fusemap_io::manifest::read_manifest(&root.join("dataset.toml")).unwrap();
    m.sensors.retain(|s| s.name == "lidar" || s.name == "rgb");
    m.captures.retain(|c| c.files.contains_key("rgb"));
    for c in &mut m.captures {
        c.files.retain(|role, _| role == "lidar" || role == "rgb");
        c.files.insert(
            "rgb_intrinsics".into(),
            format!("rgb/own_{}.yaml", c.station),
        );
    }
    m.files.clear();
    m.truth.retain(|role, _| role == "extrinsics");
    m.scene = None;
    for f in m.all_files() {
        if f.starts_with("rgb/own_") {
            continue;
        }
        std::fs::create_dir_all(copy.join(f).parent().unwrap()).unwrap();
        std::fs::copy(root.join(f), copy.join(f)).unwrap();
    }
    let truth_model =
        fusemap_io::camera_yaml::read_camera_yaml(&root.join("rgb/intrinsics.yaml")).unwrap();
    let wrong = fusemap_core::camera::CameraModel {
        fx: truth_model.fx * 1.05,
        fy: truth_model.fy * 1.05,
        ..truth_model
    };
    let write = |name: &str, c: &fusemap_core::camera::CameraModel| {
        fusemap_io::camera_yaml::write_camera_yaml(&copy.join(name), "rgb", c).unwrap();
    };
    write("rgb/intrinsics.yaml", &wrong);
    for c in &m.captures {
        write(&format!("rgb/own_{}.yaml", c.station), &truth_model);
    }
    fusemap_io::manifest::write_manifest(&copy.join("dataset.toml"), &m).unwrap();
    let own = calibrate_lidar_camera(copy, &job, &copy.join("out")).unwrap();
    assert_eq!(own.refined, reference.refined);
    assert_eq!(own.scenes.len(), 2);

    let small = fusemap_core::camera::CameraModel {
        width: truth_model.width / 2,
        ..truth_model
    };
    write("rgb/own_1.yaml", &small);
    let e = calibrate_lidar_camera(copy, &job, &copy.join("out2")).unwrap_err();
    assert!(
        e.to_string()
            .contains("rgb/image_001.png is 640 x 480 pixels"),
        "{e}"
    );
}
