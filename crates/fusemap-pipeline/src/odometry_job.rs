//! The job behind `fusemap odometry`: read detection frames ([`crate::odometry_input`]: a
//! dataset, CSV frames or a CSV recording, an MCAP, a rig of several radars), run the odometry
//! (`fusemap_radar_odometry::odometry`: DBSCAN-landmark ICP, Doppler-ICP, plain ICP, NDT or
//! Doppler dead reckoning), and
//! write the trajectory (`trajectory.tum`), the radar-only map (every detection the
//! ego-velocity found static, moved into the first frame, with its intensity) as
//! `map.glb`, `map.mcap` and `map.ply` with the trajectory, and `metrics.json`. With the
//! dataset's true trajectory the ATE and RPE are reported too, as `fusemap eval` gives them
//! (charts in `eval/`).

use crate::eval_job::{EvalJob, Metric, evaluate_trajectories, read_trajectory};
use crate::odometry_input::{ReadOptions, load_frames};
use crate::outputs::{create_dir, write_json};
use crate::{PipelineError, Result};
use fusemap_core::labelled_map::{LabelledMap, MapMetadata, MapPoint, MapPoints};
use fusemap_core::{FrameTransform, Pose, Trajectory};
use fusemap_radar_odometry::frames::Frame;
use fusemap_radar_odometry::odometry::{FrameReport, Method, Mode, OdometrySettings, odometry};
use fusemap_radar_odometry::trajectory_error::{Alignment, ErrorStats};
use serde::Serialize;
use std::path::Path;
use std::time::Instant;

/// What `odometry` measured.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OdometryMetrics {
    pub method: String,
    /// `Planar` or `Spatial` (SE(3)).
    pub mode: String,
    pub frames: usize,
    pub detections: usize,
    /// Frames that kept their prior, with the reason of the first few.
    pub skipped: usize,
    pub skipped_reasons: Vec<String>,
    /// Landmarks per frame and the share of them matched to the previous frame's
    /// (`landmark-icp`).
    pub landmarks_per_frame: f64,
    pub landmarks_matched: f64,
    pub seconds: f64,
    pub ms_per_frame: f64,
    pub map_points: usize,
    /// Against the dataset's true trajectory, SE(3)-aligned, when it has one.
    pub ate_m: Option<ErrorStats>,
    pub rpe_translation_m: Option<ErrorStats>,
    pub rpe_rotation_deg: Option<ErrorStats>,
    /// Why the errors could not be computed (a trajectory that does not move, say).
    pub eval_error: Option<String>,
    pub outputs: Vec<String>,
}

/// The method named on the command line: `landmark-icp`, `doppler-icp`, `icp`, `ndt` or
/// `doppler`.
pub fn method_named(name: &str) -> Result<Method> {
    Ok(match name {
        "landmark-icp" => Method::LandmarkIcp,
        "doppler-icp" => Method::DopplerIcp,
        "icp" => Method::Icp,
        "ndt" => Method::Ndt,
        "doppler" => Method::Doppler,
        other => {
            return Err(PipelineError::Invalid(format!(
                "--method {other}: expected landmark-icp, doppler-icp, icp, ndt or doppler"
            )));
        }
    })
}

/// The mode named on the command line: `planar` or `3d`.
pub fn mode_named(name: &str) -> Result<Mode> {
    match name {
        "planar" => Ok(Mode::Planar),
        "3d" => Ok(Mode::Spatial),
        other => Err(PipelineError::Invalid(format!(
            "--mode {other}: expected planar or 3d"
        ))),
    }
}

/// Runs the odometry on the frames at `input` (read as [`crate::odometry_input`] says) with
/// `method` in `mode`, writing into `out`.
pub fn run_odometry(
    input: &Path,
    (method, mode): (Method, Mode),
    read: &ReadOptions,
    out: &Path,
) -> Result<OdometryMetrics> {
    let (frames, truth) = load_frames(input, read)?;
    let settings = OdometrySettings {
        method,
        mode,
        ..OdometrySettings::default()
    };
    let start = Instant::now();
    let (trajectory, reports) = odometry(&frames, &settings)?;
    let seconds = start.elapsed().as_secs_f64();
    let skipped: Vec<String> = reports
        .iter()
        .filter_map(|r| r.skipped.clone().map(|s| format!("{}: {s}", r.stamp_ns)))
        .collect();
    let marks: usize = reports.iter().map(|r| r.landmarks.len()).sum();
    create_dir(out)?;
    let tum = out.join("trajectory.tum");
    fusemap_io::tum::write_tum(&tum, &trajectory)?;
    let map = radar_map(&frames, &reports, &trajectory)?;
    let mut outputs = vec!["trajectory.tum".to_owned()];
    for name in ["map.glb", "map.mcap", "map.ply"] {
        fusemap_io::format::write_map(&out.join(name), &map, None)?;
        outputs.push(name.into());
    }
    let mut metrics = OdometryMetrics {
        method: format!("{method:?}"),
        mode: format!("{mode:?}"),
        frames: frames.len(),
        detections: frames.iter().map(|f| f.detections.len()).sum(),
        skipped: skipped.len(),
        skipped_reasons: skipped.into_iter().take(5).collect(),
        landmarks_per_frame: marks as f64 / frames.len() as f64,
        landmarks_matched: reports.iter().map(|r| r.matches).sum::<usize>() as f64
            / marks.max(1) as f64,
        seconds,
        ms_per_frame: 1e3 * seconds / frames.len() as f64,
        map_points: map.points.len(),
        ate_m: None,
        rpe_translation_m: None,
        rpe_rotation_deg: None,
        eval_error: None,
        outputs,
    };
    if let Some(truth) = truth
        && let Err(e) = evaluate(&trajectory, &tum, &truth, out, &mut metrics)
    {
        tracing::warn!("no trajectory errors: {e}");
        metrics.eval_error = Some(e.to_string());
    }
    metrics.outputs.push("metrics.json".into());
    write_json(&out.join("metrics.json"), &metrics)?;
    Ok(metrics)
}

/// The ATE and RPE of `trajectory` (written at `tum`) against the truth at `truth`, with the
/// charts in `out/eval`, into `metrics`.
fn evaluate(
    trajectory: &Trajectory,
    tum: &Path,
    truth: &Path,
    out: &Path,
    metrics: &mut OdometryMetrics,
) -> Result<()> {
    let eval = out.join("eval");
    let job = |metric| EvalJob {
        metric,
        alignment: Alignment::Se3,
        max_diff_ns: 10_000_000,
    };
    let gt = read_trajectory(truth)?;
    let names = || [tum.display().to_string(), truth.display().to_string()];
    let ate = evaluate_trajectories(trajectory, &gt, names(), &job(Metric::Ate), Some(&eval))?;
    let rpe = evaluate_trajectories(
        trajectory,
        &gt,
        names(),
        &job(Metric::Rpe { delta: 1 }),
        None,
    )?;
    metrics.ate_m = Some(ate.translation_m);
    metrics.rpe_translation_m = Some(rpe.translation_m);
    metrics.rpe_rotation_deg = rpe.rotation_deg;
    metrics.outputs.extend([
        "eval/metrics.json".into(),
        "eval/trajectory.png".into(),
        "eval/error.png".into(),
    ]);
    Ok(())
}

/// Every static detection (as the odometry's Doppler ego-velocity found them; all
/// detections when it failed) moved into the first frame by the trajectory, with its intensity (sensor
/// `radar`), and the key point of every landmark (sensor `radar-landmarks`); the trajectory
/// goes with the map as `radar`.
fn radar_map(
    frames: &[Frame],
    reports: &[FrameReport],
    trajectory: &Trajectory,
) -> Result<LabelledMap> {
    let mut points = MapPoints::default();
    let poses: Vec<Pose> = trajectory.samples().iter().map(|s| s.pose).collect();
    for ((frame, report), pose) in frames.iter().zip(reports).zip(&poses) {
        let keep = |i: usize| report.is_static.as_ref().is_none_or(|s| s[i]);
        for (_, d) in frame
            .detections
            .iter()
            .enumerate()
            .filter(|(i, _)| keep(*i))
        {
            let p = pose * d.position;
            points.push(MapPoint {
                position: [p.x as f32, p.y as f32, p.z as f32],
                intensity: if d.intensity >= 0.0 && d.intensity.is_finite() {
                    d.intensity as f32
                } else {
                    f32::NAN
                },
                sensor: 1,
                ..MapPoint::default()
            })?;
        }
    }
    for (report, pose) in reports.iter().zip(&poses) {
        for key in &report.landmarks {
            let p = pose * key;
            points.push(MapPoint {
                position: [p.x as f32, p.y as f32, p.z as f32],
                rgb: [230, 60, 40],
                sensor: 2,
                ..MapPoint::default()
            })?;
        }
    }
    let mut meta = MapMetadata::default();
    meta.frames
        .add("map", "radar", FrameTransform::Timed(trajectory.clone()))?;
    meta.sensors.add(1, "radar", "radar")?;
    if reports.iter().any(|r| !r.landmarks.is_empty()) {
        meta.sensors.add(2, "radar-landmarks", "radar")?;
    }
    meta.trajectories.insert("radar".into(), trajectory.clone());
    Ok(LabelledMap::new(points, meta, "radar odometry map")?)
}
