//! Tests of `fusemap_pipeline::radar_job` (src/radar_job.rs).

use fusemap_core::plugin::VoxelGrid;
use fusemap_pipeline::radar_job::*;
use nalgebra::Point3;
use std::path::Path;

#[test]
fn the_rail_dataset_images_and_bad_input_is_refused() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../datasets/rail-iwr6843");
    let dir = tempfile::tempdir().unwrap();
    let grid = VoxelGrid {
        origin: Point3::new(0.7, -0.05, -0.0012),
        voxel: 0.008,
        dims: [80, 100, 1],
    };
    let m = image(
        &root,
        "backprojection",
        &toml::Table::new(),
        Some(grid),
        None,
        dir.path(),
    )
    .unwrap();
    assert!(m.points > 0);
    let p = m.peak_position.unwrap();
    // The strongest echo is the corner reflector at radar (1.2, 0.1).
    assert!(
        (p[0] - 1.2).abs() < 0.02 && (p[1] - 0.1).abs() < 0.02,
        "{p:?}"
    );
    let vol = fusemap_io::npy::read_npy_complex(&dir.path().join("volume.npy")).unwrap();
    assert_eq!(vol.shape, vec![1, 100, 80]);
    assert!(fusemap_io::png::read_png(&dir.path().join("mip_xy.png")).is_ok());
    let e = image(
        &root,
        "nope",
        &toml::Table::new(),
        Some(grid),
        None,
        dir.path(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("backprojection"), "{e}");
    // A truncated .bin is refused with both sizes.
    let bad = tempfile::tempdir().unwrap();
    let json = std::fs::read_to_string(root.join("radar/scan_000.json")).unwrap();
    std::fs::write(bad.path().join("scan_000.json"), json).unwrap();
    let bin = std::fs::read(root.join("radar/scan_000.bin")).unwrap();
    std::fs::write(bad.path().join("scan_000.bin"), &bin[..bin.len() - 100]).unwrap();
    let e = load_capture(&bad.path().join("scan_000.json"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("1638300 bytes") && e.contains("1638400"), "{e}");
    // NaN samples in a NumPy cube.
    let (desc, cube) =
        fusemap_io::dca1000::read_dca1000(&root.join("radar/scan_000.json")).unwrap();
    let mut data = cube.data().to_vec();
    data[5].re = f32::NAN;
    let mut d = desc.clone();
    d.data = "cube.npy".into();
    std::fs::write(
        bad.path().join("npy.json"),
        serde_json::to_string(&d).unwrap(),
    )
    .unwrap();
    let shape = desc.layout.shape();
    fusemap_io::npy::write_npy_complex(&bad.path().join("cube.npy"), &shape, &data).unwrap();
    let e = load_capture(&bad.path().join("npy.json"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("cube.npy") && e.contains("sample 5") && e.contains("finite samples"),
        "{e}"
    );
    // An empty aperture.
    d.aperture.positions.clear();
    std::fs::write(
        bad.path().join("empty.json"),
        serde_json::to_string(&d).unwrap(),
    )
    .unwrap();
    assert!(load_capture(&bad.path().join("empty.json")).is_err());
}

/// A cube with a finite but enormous sample (3e38, which would image to non-finite values)
/// fails; the output directory keeps what it held and gains nothing, not even the volume.
#[test]
fn a_failed_image_leaves_the_output_directory_as_it_was() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../datasets/rail-iwr6843");
    let dir = tempfile::tempdir().unwrap();
    let (mut desc, cube) =
        fusemap_io::dca1000::read_dca1000(&root.join("radar/scan_000.json")).unwrap();
    let mut data = cube.data().to_vec();
    data[5].re = 3e38;
    desc.data = "cube.npy".into();
    let json = dir.path().join("huge.json");
    std::fs::write(&json, serde_json::to_string(&desc).unwrap()).unwrap();
    fusemap_io::npy::write_npy_complex(&dir.path().join("cube.npy"), &desc.layout.shape(), &data)
        .unwrap();
    let out = dir.path().join("out");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("mine.txt"), b"kept").unwrap();
    let grid = VoxelGrid {
        origin: Point3::new(0.7, -0.05, -0.0012),
        voxel: 0.008,
        dims: [40, 50, 1],
    };
    let e = image(
        &json,
        "backprojection",
        &toml::Table::new(),
        Some(grid),
        None,
        &out,
    );
    let e = e.unwrap_err().to_string();
    assert!(e.contains("cube.npy") && e.contains("sample 5"), "{e}");
    let left: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left, ["mine.txt"]);
}

#[test]
fn corridor_frames_are_detected_and_written() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../datasets/corridor-odometry");
    let dir = tempfile::tempdir().unwrap();
    let m = detect_frames(&root, None, &toml::Table::new(), dir.path()).unwrap();
    assert_eq!(m.frames, 4);
    assert_eq!(m.captures.len(), 4);
    let scans =
        fusemap_io::radar_scans::read_scans_mcap(&dir.path().join("detections.mcap")).unwrap();
    assert_eq!(scans.len(), 4);
    assert_eq!(
        scans.iter().map(|s| s.detections.len()).sum::<usize>(),
        m.detections
    );
    // Frames are stamped with their captures' stamps, 200 ms apart at 5 Hz.
    assert_eq!(scans[1].stamp_ns - scans[0].stamp_ns, 200_000_000);
    let csv = fusemap_io::radar_scans::read_scan_csv(&dir.path().join("frame_0002.csv")).unwrap();
    assert_eq!(csv.detections.len(), scans[2].detections.len());
    assert!(fusemap_io::png::read_png(&dir.path().join("range_doppler.png")).is_ok());
    // A SAR scan is not a frame capture, and a dataset without raw frames says so.
    let rail = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../datasets/rail-iwr6843");
    let e = detect_frames(
        &rail.join("radar/scan_000.json"),
        None,
        &toml::Table::new(),
        dir.path(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("scan positions"), "{e}");
    let e = detect_frames(&rail, None, &toml::Table::new(), dir.path())
        .unwrap_err()
        .to_string();
    assert!(e.contains("no raw radar frames"), "{e}");
}
