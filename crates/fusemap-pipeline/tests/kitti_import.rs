//! `import kitti` on small made-up recordings in the object and raw layouts: the frames found
//! and left out, per-frame cameras where image sizes differ, a raw drive's time stamps, the
//! truth and a perturbed initial guess, and the refusal of frames from differently
//! calibrated drives.

use fusemap_core::image::{Image, PixelData};
use fusemap_io::kitti::{read_calib, write_velodyne};
use fusemap_io::manifest::read_manifest;
use fusemap_pipeline::kitti_import::{KittiImport, Perturbation, import_kitti};
use fusemap_pipeline::truth::truth_extrinsic;
use std::path::Path;

const P2: &str = "P2: 7.2e2 0 6.1e2 4.5e1 0 7.2e2 1.7e2 0.2 0 0 1 2.7e-3";
const R0: &str = "R0_rect: 0.9999 0.0098 -0.0074 -0.0099 0.9999 -0.0043 0.0074 0.0044 1.0";
const TR: &str = "Tr_velo_to_cam: 7.5e-3 -0.99997 -6.2e-4 -4.1e-3 1.5e-2 7.3e-4 -0.99989 \
                  -7.6e-2 0.99986 7.5e-3 1.5e-2 -2.7e-1";

fn scan(path: &Path) {
    let pts = [[5.0f32, 1.0, -1.0], [6.0, -2.0, 0.5], [20.0, 3.0, 1.0]];
    write_velodyne(path, &pts, &[0.1, 0.2, 0.3]).unwrap();
}

fn image(path: &Path, w: usize, h: usize) {
    let img = Image::new(w, h, 3, PixelData::U8(vec![90; w * h * 3])).unwrap();
    fusemap_io::png::write_png(path, &img).unwrap();
}

fn dirs(root: &Path, names: &[&str]) {
    for n in names {
        std::fs::create_dir_all(root.join(n)).unwrap();
    }
}

#[test]
fn an_object_layout_becomes_a_dataset_with_its_calibration_as_truth() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path().join("training");
    dirs(&root, &["velodyne", "image_2", "calib"]);
    for (name, w) in [("000000", 40), ("000001", 40), ("000002", 38)] {
        scan(&root.join(format!("velodyne/{name}.bin")));
        image(&root.join(format!("image_2/{name}.png")), w, 12);
        if name != "000001" {
            std::fs::write(
                root.join(format!("calib/{name}.txt")),
                format!("{P2}\n{R0}\n{TR}\n"),
            )
            .unwrap();
        }
    }
    let out = dir.path().join("dataset");
    let s = import_kitti(&root, &KittiImport::default(), &out).unwrap();
    assert_eq!(s.layout, "object");
    assert_eq!(s.frames, ["000000", "000002"]);
    assert!(
        s.skipped[0].starts_with("000001: no calibration"),
        "{:?}",
        s.skipped
    );
    // The two images differ in size, so each frame has its own camera model.
    assert!(s.per_capture_cameras);
    let m = read_manifest(&out.join("dataset.toml")).unwrap();
    assert_eq!(m.captures.len(), 2);
    let own = &m.captures[1].files["rgb_intrinsics"];
    let cam = fusemap_io::camera_yaml::read_camera_yaml(&out.join(own)).unwrap();
    assert_eq!(
        (cam.width, cam.height, cam.fx, cam.cx),
        (38, 12, 720.0, 610.0)
    );
    // The truth is the calibration's T_camera2_velodyne, P2's offset included; the guess is
    // the truth itself when not perturbed.
    let calib = read_calib(&root.join("calib/000000.txt")).unwrap();
    let t = calib.t_camera_lidar().unwrap();
    let truth = truth_extrinsic(&out, &m, "T_head_camera_2").unwrap();
    assert!((truth.inverse().to_homogeneous() - t.to_homogeneous()).amax() < 1e-12);
    let guess = m.sensors[1].initial_guess.unwrap().to_pose().unwrap();
    assert!((guess.to_homogeneous() - truth.to_homogeneous()).amax() < 1e-12);
    assert_eq!(
        std::fs::read(out.join("lidar/000002.bin")).unwrap(),
        std::fs::read(root.join("velodyne/000002.bin")).unwrap()
    );

    // A perturbed start lies exactly the asked angle and distance from the truth.
    let p = Perturbation {
        deg: 1.5,
        m: 0.05,
        seed: 4,
    };
    let job = KittiImport {
        frames: Some(vec!["000002".into()]),
        perturb: Some(p),
    };
    let out2 = dir.path().join("perturbed");
    let s = import_kitti(&root, &job, &out2).unwrap();
    assert_eq!(s.frames, ["000002"]);
    assert!(!s.per_capture_cameras);
    let m = read_manifest(&out2.join("dataset.toml")).unwrap();
    let start = m.sensors[1]
        .initial_guess
        .unwrap()
        .to_pose()
        .unwrap()
        .inverse();
    let angle = start.rotation.angle_to(&t.rotation).to_degrees();
    let shift = (start.translation.vector - t.translation.vector).norm();
    assert!(
        (angle - 1.5).abs() < 1e-9 && (shift - 0.05).abs() < 1e-9,
        "{angle} {shift}"
    );
    let e = import_kitti(
        &root,
        &KittiImport {
            frames: Some(vec!["000009".into()]),
            perturb: None,
        },
        &dir.path().join("none"),
    )
    .unwrap_err();
    assert!(e.to_string().contains("no frame 000009"), "{e}");
}

#[test]
fn a_raw_drive_takes_its_calibration_and_stamps_from_beside_it() {
    let dir = tempfile::tempdir().unwrap();
    let date = dir.path().join("2011_09_26");
    let drive = date.join("2011_09_26_drive_0001_sync");
    dirs(&drive, &["velodyne_points/data", "image_02/data"]);
    std::fs::write(
        date.join("calib_cam_to_cam.txt"),
        format!(
            "calib_time: 09-Jan-2012 13:57:47\nR_rect_00: {}\nP_rect_02: {}\n",
            R0.split_once(": ").unwrap().1,
            P2.split_once(": ").unwrap().1
        ),
    )
    .unwrap();
    std::fs::write(
        date.join("calib_velo_to_cam.txt"),
        "calib_time: 15-Mar-2012 11:37:16\n\
         R: 7.5e-3 -0.99997 -6.2e-4 1.5e-2 7.3e-4 -0.99989 0.99986 7.5e-3 1.5e-2\n\
         T: -4.1e-3 -7.6e-2 -2.7e-1\n",
    )
    .unwrap();
    std::fs::write(
        drive.join("image_02/timestamps.txt"),
        "2011-09-26 13:02:25.964389445\n2011-09-26 13:02:26.068211161\n",
    )
    .unwrap();
    for name in ["0000000000", "0000000001"] {
        scan(&drive.join(format!("velodyne_points/data/{name}.bin")));
        image(&drive.join(format!("image_02/data/{name}.png")), 40, 12);
    }
    let out = dir.path().join("dataset");
    let s = import_kitti(&drive, &KittiImport::default(), &out).unwrap();
    assert_eq!((s.layout, s.frames.len()), ("raw", 2));
    let m = read_manifest(&out.join("dataset.toml")).unwrap();
    // 103.821716 ms apart, as the stamps say.
    assert_eq!(m.captures[1].stamp_ns - m.captures[0].stamp_ns, 103_821_716);
    // The same calibration as the object layout's file.
    let obj = dir.path().join("000000.txt");
    std::fs::write(&obj, format!("{P2}\n{R0}\n{TR}\n")).unwrap();
    let t = read_calib(&obj).unwrap().t_camera_lidar().unwrap();
    let truth = truth_extrinsic(&out, &m, "T_head_camera_2").unwrap();
    assert!((truth.inverse().to_homogeneous() - t.to_homogeneous()).amax() < 1e-12);
}

#[test]
fn frames_of_differently_calibrated_drives_are_refused_together() {
    let dir = tempfile::tempdir().unwrap();
    let root = dir.path().join("frames");
    std::fs::create_dir_all(&root).unwrap();
    for (name, tr) in [("a", TR), ("b", &TR.replace("-2.7e-1", "-2.8e-1"))] {
        scan(&root.join(format!("{name}.bin")));
        image(&root.join(format!("{name}.png")), 40, 12);
        std::fs::write(
            root.join(format!("{name}.txt")),
            format!("{P2}\n{R0}\n{tr}\n"),
        )
        .unwrap();
    }
    let out = dir.path().join("dataset");
    let e = import_kitti(&root, &KittiImport::default(), &out).unwrap_err();
    assert!(
        e.to_string()
            .contains("different LiDAR-camera calibrations"),
        "{e}"
    );
    // Nothing was written.
    assert!(!out.join("dataset.toml").exists());
    // Either frame alone imports.
    let one = KittiImport {
        frames: Some(vec!["b".into()]),
        perturb: None,
    };
    assert_eq!(import_kitti(&root, &one, &out).unwrap().layout, "flat");
    // A folder with nothing KITTI in it says so.
    let empty = dir.path().join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let e = import_kitti(&empty, &KittiImport::default(), &out).unwrap_err();
    assert!(e.to_string().contains("no complete frame"), "{e}");
}
