//! Where `fusemap odometry` reads its detection frames from:
//! - a dataset directory: its `radar_frame_*` CSV files, and its true radar trajectory;
//! - a directory of `.csv` frames, one a file, in name order;
//! - one `.csv` recording of many frames (a frame or stamp column);
//! - an `.mcap` of `foxglove.PointCloud` or ROS 2 `sensor_msgs/msg/PointCloud2` detections;
//! - a directory of radar folders (`radar1/`, `radar2/`, ...: index-named CSV scans and a
//!   stamps file each, RadarScenes' layout; [`crate::radar_folders`]), mounted by a mounts
//!   CSV, or one such folder alone;
//! - a rig file (`.toml`) naming several radars of one platform, each with its frames (any
//!   of the above) and its mounting pose, combined into platform scans
//!   (`fusemap_radar_odometry::platform`; the rig's cycle found from the stamps unless
//!   `window_ms` gives it):
//!
//! ```toml
//! window_ms = 20            # optional: frames this close make one cycle (default: from the stamps)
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
//! [[radars]]
//! name = "right"
//! frames = "radar1/"        # index-named scans and their stamps file
//! mount = { x = 3.663, y = -0.873, yaw = -1.48418552 }   # planar: metres, radians (or yaw_deg)
//! ```
//!
//! CSV columns are read through a `Columns` map (`--columns`). With `raw`, a dataset's raw
//! frame cubes (`radar_raw_*`, or one capture `.json`) are detected through the radar imager
//! instead: range-Doppler, CA-CFAR, CS-AMP angles
//! (`fusemap_radar_imager::frame_detect`, as `fusemap radar detect --param angle=cs-amp`).

use crate::eval_job::read_trajectory;
use crate::radar_folders::{load_radar_folders, radar_folders, read_radar_folder};
use crate::radar_job::{detect_scans, frame_capture_paths};
use crate::{PipelineError, Result};
use fusemap_core::{Pose, PoseDef, TrajectorySample};
use fusemap_radar_imager::frame_detect::FrameDetector;
use fusemap_radar_odometry::frames::{Frame, frames_of_scans};
use fusemap_radar_odometry::frames_csv::{Columns, read_frames, read_recording};
use fusemap_radar_odometry::platform::{MountedRadar, combine, rig_cycle_ns};
use nalgebra::{Translation3, UnitQuaternion, Vector3};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// How the frames are read.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ReadOptions {
    pub columns: Columns,
    /// Detect raw frame cubes instead of reading detections.
    pub raw: bool,
    /// The mounts of a directory of radar folders (CSV `radar,x,y,yaw`).
    pub mounts: Option<PathBuf>,
}

/// True poses read with the frames, when the input carries or names them.
pub type Truth = Option<Vec<TrajectorySample>>;

/// The frames at `input` and the true trajectory when the input carries or names one.
pub fn load_frames(input: &Path, options: &ReadOptions) -> Result<(Vec<Frame>, Truth)> {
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
        _ if !input.join("dataset.toml").is_file() && !radar_folders(input)?.is_empty() => {
            let folders = radar_folders(input)?;
            let (radars, truth) =
                load_radar_folders(input, &folders, options.mounts.as_deref(), columns)?;
            let window = rig_cycle_ns(&radars)?;
            let frames = combine(&radars, window)?;
            (frames, (!truth.is_empty()).then_some(truth))
        }
        _ if is_radar_folder(input) => {
            let (frames, truth) = read_radar_folder(input, columns)?;
            (frames, (!truth.is_empty()).then_some(truth))
        }
        _ => {
            let (files, truth) = frame_files(input)?;
            let truth = truth.map(|t| read_trajectory(&t)).transpose()?;
            (read_frames(&files, columns)?, truth)
        }
    })
}

/// Whether `dir` is one radar's folder: index-named CSV scans and a stamps file.
fn is_radar_folder(dir: &Path) -> bool {
    dir.is_dir()
        && std::fs::read_dir(dir).is_ok_and(|entries| {
            let names: Vec<String> = entries
                .filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect();
            names
                .iter()
                .any(|n| n.contains("timestamp") && n.ends_with(".csv"))
                && names.iter().any(|n| {
                    n.strip_suffix(".csv")
                        .is_some_and(|s| s.parse::<u64>().is_ok())
                })
        })
}

/// A rig file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct Rig {
    window_ms: Option<f64>,
    truth: Option<PathBuf>,
    radars: Vec<RigRadar>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RigRadar {
    name: String,
    frames: PathBuf,
    mount: MountDef,
    columns: Option<String>,
}

/// A radar's mount: a full pose, or planar `x, y` (metres) and `yaw` (radians) or `yaw_deg`,
/// with an optional height `z`.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum MountDef {
    Pose(PoseDef),
    Planar(PlanarMount),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PlanarMount {
    x: f64,
    y: f64,
    #[serde(default)]
    z: f64,
    yaw: Option<f64>,
    yaw_deg: Option<f64>,
}

impl MountDef {
    fn pose(&self, what: &str) -> Result<Pose> {
        match self {
            MountDef::Pose(p) => Ok(p.pose()),
            MountDef::Planar(m) => {
                let yaw = match (m.yaw, m.yaw_deg) {
                    (Some(y), None) => y,
                    (None, Some(d)) => d.to_radians(),
                    _ => {
                        return Err(PipelineError::Invalid(format!(
                            "{what}: a planar mount takes yaw (radians) or yaw_deg, one of them"
                        )));
                    }
                };
                Ok(Pose::from_parts(
                    Translation3::new(m.x, m.y, m.z),
                    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
                ))
            }
        }
    }
}

/// Detections of raw frame cubes, and the dataset's true trajectory.
fn load_raw(input: &Path) -> Result<(Vec<Frame>, Truth)> {
    let mut params = toml::Table::new();
    params.insert("angle".into(), "cs-amp".into());
    let detector = FrameDetector::from_params(&params)?;
    let paths = frame_capture_paths(input)?;
    let (scans, _) = detect_scans(&paths, &detector, |_, _, _| Ok(()))?;
    let truth = dataset_truth(input)?
        .map(|t| read_trajectory(&t))
        .transpose()?;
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

fn load_rig(path: &Path, options: &ReadOptions) -> Result<(Vec<Frame>, Truth)> {
    let what = path.display();
    let text = fusemap_io::input_file::read_text(path)?;
    let rig: Rig = toml::from_str(&text)
        .map_err(|e| PipelineError::Invalid(format!("{what}: {}", e.message())))?;
    if let Some(w) = rig.window_ms
        && !(w.is_finite() && w > 0.0)
    {
        return Err(PipelineError::Invalid(format!(
            "{what}: window_ms {w} must be a positive number"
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
            mounts: None,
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
        let mount = r.mount.pose(&format!("{what}: radar {}", r.name))?;
        radars.push(MountedRadar {
            name: r.name,
            mount,
            frames,
        });
    }
    let window = match rig.window_ms {
        Some(w) => (w * 1e6) as u64,
        None => {
            rig_cycle_ns(&radars).map_err(|e| PipelineError::Invalid(format!("{what}: {e}")))?
        }
    };
    let frames =
        combine(&radars, window).map_err(|e| PipelineError::Invalid(format!("{what}: {e}")))?;
    let truth = rig
        .truth
        .map(|t| read_trajectory(&dir.join(t)))
        .transpose()?;
    Ok((frames, truth))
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
    // Index-named frames in numeric order (2.csv before 10.csv), others by name.
    files.sort_by_key(|p| {
        let stem = p.file_stem().and_then(|s| s.to_str()).unwrap_or_default();
        (stem.parse::<u64>().ok(), p.clone())
    });
    if files.is_empty() {
        return Err(PipelineError::Invalid(format!(
            "{}: no dataset.toml and no .csv detection frames",
            input.display()
        )));
    }
    Ok((files, None))
}
