//! Tests of `fusemap_sim::dataset` (src/dataset.rs).

use fusemap_core::image::PixelData;
use fusemap_sim::dataset::*;
use std::path::{Path, PathBuf};

fn datasets() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../datasets")
}

#[test]
fn the_same_seed_gives_byte_identical_files() {
    let dir = tempfile::tempdir().unwrap();
    let scene = datasets().join("rail-iwr6843/scene.toml");
    let (a, b, c) = (
        dir.path().join("a"),
        dir.path().join("b"),
        dir.path().join("c"),
    );
    simulate(&scene, &a, None, |_| {}).unwrap();
    simulate(&scene, &b, None, |_| {}).unwrap();
    simulate(&scene, &c, Some(99), |_| {}).unwrap();
    let sums = |d: &Path| std::fs::read_to_string(d.join("checksums.sha256")).unwrap();
    assert_eq!(sums(&a), sums(&b));
    assert_ne!(sums(&a), sums(&c));
    assert!(verify_checksums(&a).unwrap().is_empty());
    std::fs::write(a.join("truth/objects.csv"), "tampered").unwrap();
    assert_eq!(verify_checksums(&a).unwrap(), ["truth/objects.csv"]);
    // The radar capture is in the manifest and matches the size equation.
    let (desc, cube) = fusemap_io::dca1000::read_dca1000(&b.join("radar/scan_000.json")).unwrap();
    assert_eq!(cube.data().len(), 200 * 2 * 4 * 256);
    assert_eq!(desc.aperture.positions.len(), 200);
}

/// Every committed dataset matches its checksums, and the ones that simulate in a second
/// or two regenerate byte for byte here. room-small, chessboard and cascade-stage take
/// half a minute each in a test build; `.ci/run` regenerates all six with the release
/// binary (`fusemap simulate`) and compares the checksums.
#[test]
fn committed_datasets_are_intact_and_reproducible() {
    let dir = tempfile::tempdir().unwrap();
    for name in [
        "room-small",
        "workbench",
        "chessboard",
        "rail-iwr6843",
        "cascade-stage",
        "corridor-odometry",
    ] {
        let committed = datasets().join(name);
        assert!(
            verify_checksums(&committed).unwrap().is_empty(),
            "{name} differs from its checksums"
        );
        if !["workbench", "rail-iwr6843", "corridor-odometry"].contains(&name) {
            continue;
        }
        let fresh = dir.path().join(name);
        simulate(&committed.join("scene.toml"), &fresh, None, |_| {}).unwrap();
        let sums = |d: &Path| std::fs::read_to_string(d.join("checksums.sha256")).unwrap();
        assert_eq!(
            sums(&committed),
            sums(&fresh),
            "{name} does not regenerate byte for byte"
        );
    }
}

#[test]
fn the_loaders_read_what_the_simulator_wrote() {
    let root = datasets().join("room-small");
    let m = fusemap_io::manifest::read_manifest(&root.join("dataset.toml")).unwrap();
    assert_eq!(m.captures.len(), 7);
    let cam = fusemap_io::camera_yaml::read_camera_yaml(&root.join("rgb/intrinsics.yaml")).unwrap();
    let img = fusemap_io::png::read_png(&root.join(&m.captures[0].files["rgb"])).unwrap();
    assert_eq!(
        (img.width() as u32, img.height() as u32, img.channels()),
        (cam.width, cam.height, 3)
    );
    let raw =
        fusemap_io::png::read_png(&root.join(&m.captures[1].files["multispectral_raw"])).unwrap();
    assert!(
        matches!(raw.data(), PixelData::U16(_))
            && raw.width().is_multiple_of(3)
            && raw.height().is_multiple_of(3)
    );
    let labels =
        fusemap_io::labelme::read_labelme(&root.join(&m.captures[0].files["labelme"])).unwrap();
    let names: std::collections::BTreeSet<&str> =
        labels.shapes.iter().map(|s| s.label.as_str()).collect();
    assert!(
        names.contains("metal") && names.contains("cement"),
        "{names:?}"
    );
    let scan = fusemap_io::pcd::read_pcd(&root.join(&m.captures[0].files["lidar"])).unwrap();
    assert!(scan.len() > 20_000 && scan.column("intensity").is_some());
    // Every LiDAR point, taken into the map with the true pose, lies in the room.
    let poses = fusemap_io::tum::read_tum(&root.join("truth/lidar_poses.tum")).unwrap();
    let pose = poses.samples()[0].pose;
    for p in scan.positions().iter().step_by(97) {
        let q = pose * nalgebra::Point3::new(p[0] as f64, p[1] as f64, p[2] as f64);
        assert!(
            q.x > -0.1 && q.x < 5.1 && q.y > -0.1 && q.y < 4.1 && q.z > -0.1 && q.z < 2.9,
            "{q}"
        );
    }
}
