//! Intrinsics from the `chessboard` dataset's 16 rendered views (9 x 7 squares of 30 mm, so
//! 8 x 6 inner corners), against the camera the simulator rendered them with.

use fusemap_lidar_camera::chessboard::find_chessboard;
use fusemap_lidar_camera::intrinsics::{View, calibrate};
use nalgebra::Point2;
use std::path::Path;

/// All 16 boards found; focal lengths and principal point within 0.5 % of truth, each
/// distortion coefficient within 3 of its standard deviations (these views of a 24 x 18 cm
/// board in the middle of the image leave k2 and k3 nearly free), RMS under 0.3 px, as asked.
#[test]
fn the_chessboard_dataset_calibrates_to_the_rendering_camera() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../datasets/chessboard");
    let truth =
        fusemap_io::camera_yaml::read_camera_yaml(&root.join("rgb/intrinsics.yaml")).unwrap();
    let manifest = fusemap_io::manifest::read_manifest(&root.join("dataset.toml")).unwrap();
    let target: Vec<Point2<f64>> = (0..6)
        .flat_map(|r| (0..8).map(move |c| Point2::new(0.03 * c as f64, 0.03 * r as f64)))
        .collect();
    let mut views = Vec::new();
    for c in &manifest.captures {
        let img = fusemap_io::png::read_png(&root.join(&c.files["rgb"])).unwrap();
        match find_chessboard(&img, 8, 6) {
            Ok(image) => views.push(View {
                target: target.clone(),
                image,
            }),
            Err(e) => println!("{}: {e}", c.files["rgb"]),
        }
    }
    println!("{} of {} views found", views.len(), manifest.captures.len());
    assert_eq!(views.len(), 16);
    let cal = calibrate(&views, truth.width, truth.height).unwrap();
    let k = cal.camera;
    println!(
        "{k:?}\nRMS {:.3} px, per view {:?}\nsd {:?}",
        cal.rms, cal.view_rms, cal.std_dev
    );
    let rel = |a: f64, b: f64| (a / b - 1.0).abs();
    assert!(rel(k.fx, truth.fx) < 0.005 && rel(k.fy, truth.fy) < 0.005);
    assert!(
        rel(k.cx, truth.cx) < 0.005 && rel(k.cy, truth.cy) < 0.005,
        "cx {} cy {}",
        k.cx,
        k.cy
    );
    for (i, (d, t)) in k.distortion.iter().zip(truth.distortion).enumerate() {
        assert!(
            (d - t).abs() < 3.0 * cal.std_dev[4 + i],
            "distortion {i}: {d} vs {t}"
        );
    }
    assert!(cal.rms < 0.3);
}
