//! Where `fusemap odometry` reads its detection frames from:
//! - a dataset directory: its `radar_frame_*` CSV files, and its true radar trajectory;
//! - a directory of `.csv` frames, one a file, in name order;
//! - one `.csv` recording of many frames (a frame or stamp column);
//! - an `.mcap` of `foxglove.PointCloud` or ROS 2 `sensor_msgs/msg/PointCloud2` detections;
//! - a rig file (`.toml`) naming several radars of one platform, each with its frames (any
//!   of the above) and its mounting pose, combined into platform scans
//!   (`fusemap_radar_odometry::platform`):
//!
//! ```toml
//! window_ms = 20            # frames this close make one cycle (default 20)
//! truth = "truth.tum"       # optional: the platform's true trajectory
//! [[radars]]
//! name = "front"
//! frames = "front.mcap"     # relative to the rig file
//! mount = { translation = [0.4, 0.0, 0.3], rpy_deg = [0.0, 0.0, 0.0] }
//! [[radars]]
//! name = "left"
//! frames = "left/"
//! columns = "velocity=doppler"   # optional: this radar's own CSV column names
//! mount = { translation = [0.0, 0.25, 0.3], rpy_deg = [0.0, 0.0, 90.0] }
//! ```
//!
//! CSV columns are read through a `Columns` map (`--columns`). With `raw`, a dataset's raw
//! frame cubes (`radar_raw_*`, or one capture `.json`) are detected through the radar imager
//! instead: range-Doppler, CA-CFAR, CS-AMP angles
//! (`fusemap_radar_imager::frame_detect`, as `fusemap radar detect --param angle=cs-amp`).

use crate::radar_job::{detect_scans, frame_capture_paths};
use crate::{PipelineError, Result};
use fusemap_core::PoseDef;
use fusemap_radar_imager::frame_detect::FrameDetector;
use fusemap_radar_odometry::frames::{Frame, frames_of_scans};
use fusemap_radar_odometry::frames_csv::{Columns, read_frames, read_recording};
use fusemap_radar_odometry::platform::{MountedRadar, combine};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// How the frames are read.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReadOptions {
    pub columns: Columns,
    /// Detect raw frame cubes instead of reading detections.
    pub raw: bool,
}

/// The frames at `input` and the true trajectory when the input names one.
pub fn load_frames(input: &Path, options: &ReadOptions) -> Result<(Vec<Frame>, Option<PathBuf>)> {
    if options.raw {
        return load_raw(input);
    }
    let columns = &options.columns;
    let ext = input.extension().and_then(|x| x.to_str()).unwrap_or("");
    Ok(match ext {
        "mcap" => {
            let scans = fusemap_io::radar_scans::read_scans_mcap(input)?;
            (frames_of_scans(&scans)?, None)
        }
        "csv" => (read_recording(input, columns)?, None),
        "toml" if input.file_name().is_some_and(|n| n != "dataset.toml") => {
            load_rig(input, options)?
        }
        _ => {
            let (files, truth) = frame_files(input)?;
            (read_frames(&files, columns)?, truth)
        }
    })
}

/// A rig file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Rig {
    #[serde(default = "default_window_ms")]
    window_ms: f64,
    truth: Option<PathBuf>,
    radars: Vec<RigRadar>,
}

fn default_window_ms() -> f64 {
    20.0
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RigRadar {
    name: String,
    frames: PathBuf,
    mount: PoseDef,
    columns: Option<String>,
}

/// Detections of raw frame cubes, and the dataset's true trajectory.
fn load_raw(input: &Path) -> Result<(Vec<Frame>, Option<PathBuf>)> {
    let mut params = toml::Table::new();
    params.insert("angle".into(), "cs-amp".into());
    let detector = FrameDetector::from_params(&params)?;
    let paths = frame_capture_paths(input)?;
    let (scans, _) = detect_scans(&paths, &detector, |_, _, _| Ok(()))?;
    let truth = dataset_truth(input)?;
    Ok((frames_of_scans(&scans)?, truth))
}

/// The true radar trajectory a dataset directory names, if any.
fn dataset_truth(input: &Path) -> Result<Option<PathBuf>> {
    let manifest = input.join("dataset.toml");
    if !manifest.is_file() {
        return Ok(None);
    }
    let m = fusemap_io::manifest::read_manifest(&manifest)?;
    Ok(m.truth.get("radar_odometry_poses").map(|t| input.join(t)))
}

fn load_rig(path: &Path, options: &ReadOptions) -> Result<(Vec<Frame>, Option<PathBuf>)> {
    let what = path.display();
    let text = std::fs::read_to_string(path).map_err(|error| PipelineError::Os {
        path: path.into(),
        error,
    })?;
    let rig: Rig = toml::from_str(&text)
        .map_err(|e| PipelineError::Invalid(format!("{what}: {}", e.message())))?;
    if !(rig.window_ms.is_finite() && rig.window_ms >= 0.0) {
        return Err(PipelineError::Invalid(format!(
            "{what}: window_ms {} must be a non-negative number",
            rig.window_ms
        )));
    }
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut radars = Vec::new();
    for r in rig.radars {
        let own = ReadOptions {
            columns: match r.columns.as_deref() {
                Some(spec) => Columns::parse(spec)?,
                None => options.columns.clone(),
            },
            raw: false,
        };
        let source = dir.join(&r.frames);
        if source.extension().is_some_and(|x| x == "toml") {
            return Err(PipelineError::Invalid(format!(
                "{what}: radar {}: its frames are another rig file",
                r.name
            )));
        }
        let (frames, _) = load_frames(&source, &own)
            .map_err(|e| PipelineError::Invalid(format!("{what}: radar {}: {e}", r.name)))?;
        radars.push(MountedRadar {
            name: r.name,
            mount: r.mount.pose(),
            frames,
        });
    }
    let frames = combine(&radars, (rig.window_ms * 1e6) as u64)
        .map_err(|e| PipelineError::Invalid(format!("{what}: {e}")))?;
    Ok((frames, rig.truth.map(|t| dir.join(t))))
}

/// The frame files `input` stands for, in name order, and the true trajectory when a
/// dataset names one.
fn frame_files(input: &Path) -> Result<(Vec<PathBuf>, Option<PathBuf>)> {
    let manifest = input.join("dataset.toml");
    if manifest.is_file() {
        let m = fusemap_io::manifest::read_manifest(&manifest)?;
        let files: Vec<PathBuf> = m
            .files
            .iter()
            .filter(|(k, _)| k.starts_with("radar_frame_"))
            .map(|(_, v)| input.join(v))
            .collect();
        if files.is_empty() {
            return Err(PipelineError::Invalid(format!(
                "{}: the dataset has no radar detection frames (radar_frame_* files)",
                input.display()
            )));
        }
        return Ok((files, dataset_truth(input)?));
    }
    let entries = std::fs::read_dir(input).map_err(|error| PipelineError::Os {
        path: input.into(),
        error,
    })?;
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "csv"))
        .collect();
    files.sort();
    if files.is_empty() {
        return Err(PipelineError::Invalid(format!(
            "{}: no dataset.toml and no .csv detection frames",
            input.display()
        )));
    }
    Ok((files, None))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The corridor's frames, split between two radars of a rig: one the corridor's radar
    /// (mounted at the platform origin), one a copy mounted 0.3 m to the left and turned
    /// 90 deg, its detections moved into its own frame; the rig's scans hold both radars'
    /// detections back where the corridor's are.
    #[test]
    fn a_rig_of_two_radars_reads_as_platform_scans() {
        let ws = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let corridor = ws.join("datasets/corridor-odometry");
        let (frames, _) = load_frames(&corridor, &ReadOptions::default()).unwrap();
        let frames = &frames[..5];
        let tmp = tempfile::tempdir().unwrap();
        let mount = PoseDef {
            translation: [0.0, 0.3, 0.0],
            rpy_deg: [0.0, 0.0, 90.0],
        };
        let inverse = mount.pose().inverse();
        std::fs::create_dir(tmp.path().join("left")).unwrap();
        for (k, f) in frames.iter().enumerate() {
            let mut text = format!(
                "# stamp_ns {}\nx_m,y_m,z_m,doppler,intensity\n",
                f.stamp_ns + 5_000_000
            );
            for d in &f.detections {
                let p = inverse * d.position;
                text += &format!(
                    "{},{},{},{},{}\n",
                    p.x, p.y, p.z, d.radial_velocity, d.intensity
                );
            }
            std::fs::write(tmp.path().join(format!("left/{k:03}.csv")), text).unwrap();
        }
        let rig = tmp.path().join("rig.toml");
        std::fs::write(
            &rig,
            format!(
                "[[radars]]\nname = \"main\"\nframes = \"{}\"\nmount = {{ translation = [0.0, 0.0, 0.0] }}\n\
                 [[radars]]\nname = \"left\"\nframes = \"left\"\ncolumns = \"velocity=doppler\"\n\
                 mount = {{ translation = [0.0, 0.3, 0.0], rpy_deg = [0.0, 0.0, 90.0] }}\n",
                corridor.display()
            ),
        )
        .unwrap();
        let (scans, truth) = load_frames(&rig, &ReadOptions::default()).unwrap();
        assert!(truth.is_none());
        // The corridor's 197 frames, five of them joined by the left radar's.
        assert_eq!(scans.len(), 197);
        for (s, f) in scans.iter().zip(frames) {
            assert_eq!(s.stamp_ns, f.stamp_ns + 2_500_000);
            assert_eq!(s.detections.len(), 2 * f.detections.len());
            let (a, b) = s.detections.split_at(f.detections.len());
            for ((x, y), d) in a.iter().zip(b).zip(&f.detections) {
                assert!((x.position - d.position).norm() < 1e-9);
                assert!((y.position - d.position).norm() < 1e-5);
                assert!((y.sensor.coords - nalgebra::Vector3::new(0.0, 0.3, 0.0)).norm() < 1e-12);
            }
        }
        // A radar whose frames cannot be read is named.
        std::fs::write(
            &rig,
            "[[radars]]\nname = \"rear\"\nframes = \"nowhere\"\nmount = { translation = [0.0, 0.0, 0.0] }\n",
        )
        .unwrap();
        let e = load_frames(&rig, &ReadOptions::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("radar rear"), "{e}");
    }
}
