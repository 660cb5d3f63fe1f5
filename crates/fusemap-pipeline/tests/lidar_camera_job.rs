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

/// Seed 002's chain, DLT then edges: with the camera's guess 8 deg and 30 cm off (outside the
/// edge search's reach), the edges alone do not find the mount (the fit leaves its search
/// region and says so); 16 LiDAR-pixel pairs (scan
/// points seen by the camera at the true mount, pixels with 0.5 px noise) give a DLT start
/// within 1 deg (16 pairs at 0.5 px on a 640 px image fix the pose to a fraction of a degree)
/// from which the edges bring the rotation within 0.4 deg, as from the dataset's own guess.
/// Pixels shuffled among the pairs are mismatched: the start is refused, naming the file.
#[test]
fn a_dlt_of_picked_pairs_starts_the_edges() {
    use fusemap_core::{Pose, PoseRecord};
    use nalgebra::{UnitQuaternion, Vector3};
    use rand::{Rng, SeedableRng};
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../datasets/room-small");
    let dir = tempfile::tempdir().unwrap();
    let copy = dir.path();
    let mut m = fusemap_io::manifest::read_manifest(&root.join("dataset.toml")).unwrap();
    let truth = |key: &str| fusemap_pipeline::truth::truth_extrinsic(&root, &m, key).unwrap();
    let t_camera_lidar = truth("T_head_camera").inverse() * truth("T_head_lidar");
    for f in m.all_files() {
        std::fs::create_dir_all(copy.join(f).parent().unwrap()).unwrap();
        std::fs::copy(root.join(f), copy.join(f)).unwrap();
    }
    let rgb = m.sensors.iter_mut().find(|s| s.name == "rgb").unwrap();
    let guess = rgb.initial_guess.unwrap().to_pose().unwrap();
    let kick = Pose::from_parts(
        nalgebra::Translation3::new(0.3, 0.0, 0.0),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 8f64.to_radians()),
    );
    rgb.initial_guess = Some(PoseRecord::from(&(guess * kick)));
    fusemap_io::manifest::write_manifest(&copy.join("dataset.toml"), &m).unwrap();

    let camera =
        fusemap_io::camera_yaml::read_camera_yaml(&root.join("rgb/intrinsics.yaml")).unwrap();
    let scan = fusemap_io::pcd::read_pcd(&root.join("lidar/scan_000.pcd")).unwrap();
    let mut rng = rand::rngs::StdRng::seed_from_u64(7);
    let mut rows = Vec::new();
    while rows.len() < 16 {
        let p = scan.positions()[rng.gen_range(0..scan.len())];
        let x = nalgebra::Point3::new(p[0] as f64, p[1] as f64, p[2] as f64);
        if let Some(px) = camera.project(&(t_camera_lidar * x))
            && camera.contains(&px)
        {
            let noise = |r: &mut rand::rngs::StdRng| r.gen_range(-0.87..0.87); // sd 0.5 px
            rows.push((x, px.x + noise(&mut rng), px.y + noise(&mut rng)));
        }
    }
    let write_pairs = |name: &str, rows: &[(nalgebra::Point3<f64>, f64, f64)]| {
        let mut text = String::from("id,x_m,y_m,z_m,u_px,v_px\n");
        for (k, (x, u, v)) in rows.iter().enumerate() {
            text += &format!("p{k},{},{},{},{u},{v}\n", x.x, x.y, x.z);
        }
        std::fs::write(copy.join(name), text).unwrap();
        copy.join(name)
    };
    let pairs = write_pairs("pairs.csv", &rows);

    // From the kicked guess the edge fit leaves its search region and says so, or ends off.
    match calibrate_lidar_camera(copy, &LidarCameraJob::default(), &copy.join("a")) {
        Err(e) => assert!(e.to_string().contains("search region"), "{e}"),
        Ok(r) => assert!(r.refined_error.unwrap().rotation_deg > 1.0),
    }
    let job = LidarCameraJob {
        pairs: Some(pairs),
        ..LidarCameraJob::default()
    };
    let chained = calibrate_lidar_camera(copy, &job, &copy.join("b")).unwrap();
    let (start, end) = (
        chained.initial_error.unwrap(),
        chained.refined_error.unwrap(),
    );
    let dlt = chained.dlt_start.as_ref().unwrap();
    println!("DLT {dlt:?}: {start:?} -> {end:?}");
    assert!(start.rotation_deg < 1.0, "{start:?}");
    assert!(end.rotation_deg < 0.4, "{end:?}");
    assert!(chained.warnings.iter().all(|w| !w.contains("focal")));

    let mut shuffled = rows.clone();
    for k in 0..shuffled.len() {
        let j = (k * 7 + 3) % shuffled.len();
        let (u, v) = (shuffled[j].1, shuffled[j].2);
        shuffled[j].1 = shuffled[k].1;
        shuffled[j].2 = shuffled[k].2;
        shuffled[k].1 = u;
        shuffled[k].2 = v;
    }
    let bad = LidarCameraJob {
        pairs: Some(write_pairs("shuffled.csv", &shuffled)),
        ..LidarCameraJob::default()
    };
    let e = calibrate_lidar_camera(copy, &bad, &copy.join("c"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("shuffled.csv") && e.contains("matched"), "{e}");
}
