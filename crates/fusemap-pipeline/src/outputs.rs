//! Writing a job's outputs: its directory and its JSON and TOML files (atomically, so a failed
//! run leaves no half-written file).

use crate::{PipelineError, Result};
use fusemap_io::atomic::{os_err, write_atomic};
use serde::Serialize;
use std::io::Write;
use std::path::Path;

/// One written file: its name, size and how long writing it took.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Output {
    pub file: String,
    pub bytes: u64,
    pub write_seconds: f64,
}

/// Writes `value` as pretty JSON to `path`.
pub fn write_json(path: &Path, value: &impl Serialize) -> Result<()> {
    let text =
        serde_json::to_string_pretty(value).map_err(|e| PipelineError::Invalid(e.to_string()))?;
    write_text(path, &text)
}

/// Writes `value` as TOML to `path`.
pub fn write_toml(path: &Path, value: &impl Serialize) -> Result<()> {
    let text = toml::to_string(value).map_err(|e| PipelineError::Invalid(e.to_string()))?;
    write_text(path, &text)
}

/// Writes `text` to `path`.
pub fn write_text(path: &Path, text: &str) -> Result<()> {
    Ok(write_atomic(path, |w| {
        w.write_all(text.as_bytes()).map_err(os_err(path))
    })?)
}

/// Writes a 4 x 4 transform to `path` as Open3D and small_gicp print one: a row a line, so
/// `numpy.loadtxt` reads it.
pub fn write_matrix(path: &Path, m: &[[f64; 4]; 4]) -> Result<()> {
    let rows: String = m
        .iter()
        .map(|row| {
            let cells: Vec<String> = row.iter().map(|v| format!("{v:.12e}")).collect();
            cells.join(" ") + "\n"
        })
        .collect();
    write_text(path, &rows)
}

/// The 4 x 4 homogeneous matrix of `pose`, row by row.
pub fn pose_matrix(pose: &fusemap_core::Pose) -> [[f64; 4]; 4] {
    let m = pose.to_homogeneous();
    std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)]))
}

/// Creates the output directory `out` and its parents; `out` (or a parent) being a file is an
/// error that says so.
pub fn create_dir(out: &Path) -> Result<()> {
    if let Some(file) = out.ancestors().find(|a| a.is_file()) {
        return Err(PipelineError::Invalid(format!(
            "{}: {} is a file, and an output directory is needed there",
            out.display(),
            file.display()
        )));
    }
    std::fs::create_dir_all(out).map_err(|error| PipelineError::Os {
        path: out.into(),
        error,
    })
}
