//! The camera calibration job behind `fusemap calibrate intrinsics`: find the chessboard in
//! every RGB capture of a dataset, calibrate the camera (Zhang, then Levenberg-Marquardt with
//! Brown-Conrady distortion), and write OpenCV YAML and the per-view errors.

use crate::outputs::write_json;
use crate::{PipelineError, Result};
use fusemap_lidar_camera::chessboard::find_chessboard;
use fusemap_lidar_camera::intrinsics::{View, calibrate};
use nalgebra::Point2;
use serde::Serialize;
use std::path::Path;

/// The chessboard: inner corners per row and per column, square side in metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Board {
    pub cols: usize,
    pub rows: usize,
    pub square_m: f64,
}

/// What `calibrate intrinsics` measured.
#[derive(Debug, Clone, Serialize)]
pub struct IntrinsicsMetrics {
    pub views_found: Vec<String>,
    pub views_skipped: Vec<(String, String)>,
    pub fx: f64,
    pub fy: f64,
    pub cx: f64,
    pub cy: f64,
    pub distortion: [f64; 5],
    /// Standard deviations of fx, fy, cx, cy, k1, k2, p1, p2, k3.
    pub std_dev: [f64; 9],
    pub rms_px: f64,
    pub view_rms_px: Vec<f64>,
    /// Seconds of the calibration proper (detection excluded).
    pub calibrate_seconds: f64,
    /// The detected corners of each view found, pixels, row by row.
    pub corners: Vec<Vec<[f64; 2]>>,
}

/// Calibrates the camera of the dataset at `root` from its `rgb` captures; writes the camera
/// as OpenCV YAML to `out` and the metrics as JSON beside it (`out` with `.json`).
pub fn intrinsics(root: &Path, board: Board, out: &Path) -> Result<IntrinsicsMetrics> {
    let m = fusemap_io::manifest::read_manifest(&root.join("dataset.toml"))?;
    let target: Vec<Point2<f64>> = (0..board.rows)
        .flat_map(|r| {
            (0..board.cols)
                .map(move |c| Point2::new(board.square_m * c as f64, board.square_m * r as f64))
        })
        .collect();
    let (mut views, mut found, mut skipped) = (Vec::new(), Vec::new(), Vec::new());
    let mut size = None;
    for c in &m.captures {
        let Some(rel) = c.files.get("rgb") else {
            continue;
        };
        let img = fusemap_io::png::read_png(&root.join(rel))?;
        size = Some((img.width() as u32, img.height() as u32));
        match find_chessboard(&img, board.cols, board.rows) {
            Ok(image) => {
                views.push(View {
                    target: target.clone(),
                    image,
                });
                found.push(rel.clone());
            }
            Err(e) => skipped.push((rel.clone(), e.to_string())),
        }
    }
    let (w, h) = size.ok_or_else(|| {
        PipelineError::Invalid(format!(
            "{}: the dataset has no rgb captures",
            root.display()
        ))
    })?;
    let start = std::time::Instant::now();
    let cal = calibrate(&views, w, h)?;
    let calibrate_seconds = start.elapsed().as_secs_f64();
    fusemap_io::camera_yaml::write_camera_yaml(out, "rgb", &cal.camera)?;
    let k = cal.camera;
    let metrics = IntrinsicsMetrics {
        views_found: found,
        views_skipped: skipped,
        fx: k.fx,
        fy: k.fy,
        cx: k.cx,
        cy: k.cy,
        distortion: k.distortion,
        std_dev: cal.std_dev,
        rms_px: cal.rms,
        view_rms_px: cal.view_rms,
        calibrate_seconds,
        corners: views
            .iter()
            .map(|v| v.image.iter().map(|p| [p.x, p.y]).collect())
            .collect(),
    };
    write_json(&out.with_extension("json"), &metrics)?;
    Ok(metrics)
}
