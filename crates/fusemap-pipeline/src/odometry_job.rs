//! The job behind `fusemap odometry`: read detection frames ([`crate::odometry_input`]: a
//! dataset, CSV frames or a CSV recording, an MCAP, a rig of several radars), run the odometry
//! (`fusemap_radar_odometry::odometry`: DBSCAN-landmark ICP, Doppler-ICP, plain ICP, NDT or
//! Doppler dead reckoning), and
//! write the trajectory (`trajectory.tum`), the radar-only map (every detection the
//! ego-velocity found static, moved into the first frame, with its intensity) as
//! `map.glb`, `map.mcap` and `map.ply` with the trajectory, and `metrics.json`. With the
//! dataset's true trajectory the ATE and RPE are reported too, as `fusemap eval` gives them
//! (charts in `eval/`).

use crate::eval_job::{EvalJob, Metric, evaluate_trajectories};
use crate::odometry_input::{ReadOptions, load_frames};
use crate::outputs::write_json;
use crate::{PipelineError, Result};
use fusemap_core::labelled_map::{LabelledMap, MapMetadata, MapPoint, MapPoints};
use fusemap_core::{FrameTransform, Pose, Trajectory, TrajectorySample};
use fusemap_radar_odometry::divergence::{Divergence, DivergenceSettings, divergence};
use fusemap_radar_odometry::frames::Frame;
use fusemap_radar_odometry::odometry::{
    FrameReport, Method, Mode, OdometrySettings, dead_reckoning, odometry,
};
use fusemap_radar_odometry::platform::compensate;
use fusemap_radar_odometry::trajectory_error::{Alignment, ErrorStats};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What `odometry` measured.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OdometryMetrics {
    pub method: String,
    /// `Planar` or `Spatial` (SE(3)).
    pub mode: String,
    pub frames: usize,
    pub detections: usize,
    /// Frames that kept their prior, how many for each reason (numbers in the reasons
    /// written as `N`), and the first few in full.
    pub skipped: usize,
    pub skipped_by_reason: BTreeMap<String, usize>,
    pub skipped_reasons: Vec<String>,
    /// Landmarks per frame and the share of them matched to the previous frame's
    /// (`landmark-icp`); map pairs per frame (`doppler-window`).
    pub landmarks_per_frame: f64,
    pub landmarks_matched: f64,
    pub map_pairs_per_frame: f64,
    /// Frames whose Doppler gave a yaw rate, and the median range-rate noise (m/s).
    pub doppler_yaw_rate_frames: usize,
    pub doppler_sigma_mps: Option<f64>,
    /// Reading the input, and the odometry itself.
    pub read_seconds: f64,
    pub seconds: f64,
    pub ms_per_frame: f64,
    pub ms_per_frame_with_io: f64,
    pub map_points: usize,
    /// The range scale the registration tolerances were multiplied by (median range / 5 m).
    pub range_scale: f64,
    /// Frames where the estimate departs from the recording's Doppler dead reckoning
    /// (`fusemap_radar_odometry::divergence`); none for `doppler` itself.
    pub divergence: Option<Divergence>,
    /// Against the true trajectory, SE(3)-aligned, when there is one.
    pub ate_m: Option<ErrorStats>,
    pub rpe_translation_m: Option<ErrorStats>,
    pub rpe_rotation_deg: Option<ErrorStats>,
    /// Why the errors could not be computed (a trajectory that does not move, say).
    pub eval_error: Option<String>,
    pub outputs: Vec<String>,
}

/// The method named on the command line: `landmark-icp`, `doppler-icp`, `doppler-window`,
/// `icp`, `ndt` or `doppler`.
pub fn method_named(name: &str) -> Result<Method> {
    Ok(match name {
        "landmark-icp" => Method::LandmarkIcp,
        "doppler-icp" => Method::DopplerIcp,
        "doppler-window" => Method::DopplerWindow,
        "icp" => Method::Icp,
        "ndt" => Method::Ndt,
        "doppler" => Method::Doppler,
        other => {
            return Err(PipelineError::Invalid(format!(
                "--method {other}: expected landmark-icp, doppler-icp, doppler-window, icp, ndt \
                 or doppler"
            )));
        }
    })
}

/// The name of `method` on the command line.
pub fn method_name(method: Method) -> &'static str {
    match method {
        Method::LandmarkIcp => "landmark-icp",
        Method::DopplerIcp => "doppler-icp",
        Method::DopplerWindow => "doppler-window",
        Method::Icp => "icp",
        Method::Ndt => "ndt",
        Method::Doppler => "doppler",
    }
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

/// What `fusemap odometry` runs.
#[derive(Debug, Clone, PartialEq)]
pub struct OdometryJob {
    pub method: Method,
    pub mode: Mode,
    pub read: ReadOptions,
    /// The true trajectory (TUM, KITTI or a CSV of planar poses), over what the input carries.
    pub truth: Option<PathBuf>,
    /// Hold the sideways velocity at the platform's origin at zero (a car's rear axle)...
    pub nonholonomic: bool,
    /// ... to within this standard deviation, m/s (0: exactly).
    pub side_slip_mps: f64,
}

/// The number-free form of a skip reason, so that reasons group (`only 3 of 40 ...` and
/// `only 5 of 52 ...` are one).
fn reason_kind(reason: &str) -> String {
    let mut out = String::new();
    let mut in_number = false;
    for c in reason.chars() {
        if c.is_ascii_digit() || (in_number && c == '.') {
            if !in_number {
                out.push('N');
            }
            in_number = true;
        } else {
            in_number = false;
            out.push(c);
        }
    }
    out
}

/// Runs `job` on the frames at `input`, writing into `out`.
pub fn run_odometry(input: &Path, job: &OdometryJob, out: &Path) -> Result<OdometryMetrics> {
    let read_start = Instant::now();
    let (frames, carried) = load_frames(input, &job.read)?;
    let truth = match &job.truth {
        Some(path) => Some(crate::eval_job::read_trajectory(path)?),
        None => carried,
    };
    let read_seconds = read_start.elapsed().as_secs_f64();
    let mut settings = OdometrySettings {
        method: job.method,
        mode: job.mode,
        ..OdometrySettings::default()
    };
    settings.ego.nonholonomic = job.nonholonomic;
    settings.ego.side_slip_mps = job.side_slip_mps;
    let scale = range_scale(&frames);
    settings.scale_to_range(scale);
    let start = Instant::now();
    let (trajectory, reports) = odometry(&frames, &settings)?;
    let seconds = start.elapsed().as_secs_f64();
    let skipped: Vec<String> = reports
        .iter()
        .filter_map(|r| r.skipped.clone().map(|s| format!("{}: {s}", r.stamp_ns)))
        .collect();
    let mut by_reason: BTreeMap<String, usize> = BTreeMap::new();
    for r in reports.iter().filter_map(|r| r.skipped.as_deref()) {
        *by_reason.entry(reason_kind(r)).or_default() += 1;
    }
    for (reason, n) in &by_reason {
        tracing::warn!("{n} of {} frames kept their prior: {reason}", frames.len());
    }
    let diverged = (job.method != Method::Doppler && job.mode == Mode::Planar)
        .then(|| doppler_divergence(&frames, &reports, &trajectory))
        .transpose()?
        .flatten();
    if let Some(d) = diverged.as_ref().filter(|d| !d.flagged_frames.is_empty()) {
        tracing::warn!(
            "{} of {} frames depart from the Doppler dead reckoning beyond the bound (worst \
             {:.1} m of path, {:.1} deg of heading over {} m): the estimate may have diverged",
            d.flagged_frames.len(),
            frames.len(),
            d.worst_path_m,
            d.worst_heading_deg,
            d.settings.window_m
        );
    }
    let marks: usize = reports.iter().map(|r| r.landmarks.len()).sum();
    let mut sigmas: Vec<f64> = reports.iter().filter_map(|r| r.doppler_sigma_mps).collect();
    sigmas.sort_by(f64::total_cmp);
    let staging = crate::staging::Staging::new(out, "odometry")?;
    let out = &staging.dir().to_path_buf();
    let tum = out.join("trajectory.tum");
    fusemap_io::tum::write_tum(&tum, &trajectory)?;
    let map = radar_map(&frames, &reports, &trajectory)?;
    let mut outputs = vec!["trajectory.tum".to_owned()];
    for name in ["map.glb", "map.mcap", "map.ply"] {
        fusemap_io::format::write_map(&out.join(name), &map, None)?;
        outputs.push(name.into());
    }
    let n = frames.len() as f64;
    let mut metrics = OdometryMetrics {
        method: method_name(job.method).into(),
        mode: format!("{:?}", job.mode),
        frames: frames.len(),
        detections: frames.iter().map(|f| f.detections.len()).sum(),
        skipped: skipped.len(),
        skipped_by_reason: by_reason,
        skipped_reasons: skipped.into_iter().take(5).collect(),
        landmarks_per_frame: marks as f64 / n,
        landmarks_matched: if job.method == Method::LandmarkIcp {
            reports.iter().map(|r| r.matches).sum::<usize>() as f64 / marks.max(1) as f64
        } else {
            0.0
        },
        map_pairs_per_frame: if job.method == Method::DopplerWindow {
            reports.iter().map(|r| r.matches).sum::<usize>() as f64 / n
        } else {
            0.0
        },
        doppler_yaw_rate_frames: reports.iter().filter(|r| r.yaw_rate.is_some()).count(),
        doppler_sigma_mps: sigmas.get(sigmas.len() / 2).copied(),
        read_seconds,
        seconds,
        ms_per_frame: 1e3 * seconds / n,
        ms_per_frame_with_io: 1e3 * (seconds + read_seconds) / n,
        map_points: map.points.len(),
        range_scale: scale,
        divergence: diverged,
        ate_m: None,
        rpe_translation_m: None,
        rpe_rotation_deg: None,
        eval_error: None,
        outputs,
    };
    if let Some(truth) = truth {
        let truth_tum = out.join("truth.tum");
        write_samples_tum(&truth_tum, &truth)?;
        metrics.outputs.push("truth.tum".into());
        if let Err(e) = evaluate(&trajectory, &tum, &truth, out, &mut metrics) {
            tracing::warn!("no trajectory errors: {e}");
            metrics.eval_error = Some(e.to_string());
        }
    }
    metrics.outputs.push("metrics.json".into());
    metrics.outputs.push("report.md".into());
    write_json(&out.join("metrics.json"), &metrics)?;
    write_report(&out.join("report.md"), &metrics)?;
    staging.commit()?;
    Ok(metrics)
}

/// How much farther the recording sees than the indoor radar the defaults were set for:
/// its median detection range over 5 m, at least 1 and at most 8 (40 m and beyond). A
/// detection's cross-range error grows with its range, so the registration's tolerances
/// grow with this ([`OdometrySettings::scale_to_range`]).
fn range_scale(frames: &[Frame]) -> f64 {
    let mut ranges: Vec<f64> = frames
        .iter()
        .step_by((frames.len() / 200).max(1))
        .flat_map(|f| &f.detections)
        .map(|d| (d.position - d.sensor).norm())
        .filter(|r| r.is_finite())
        .collect();
    if ranges.is_empty() {
        return 1.0;
    }
    ranges.sort_by(f64::total_cmp);
    (ranges[ranges.len() / 2] / 5.0).clamp(1.0, 8.0)
}

/// The divergence of `trajectory` from the Doppler dead reckoning of the same frames (from
/// the run's own reports, so the ego-motion is not estimated twice); `None` when no frame
/// has a Doppler ego-motion.
fn doppler_divergence(
    frames: &[Frame],
    reports: &[FrameReport],
    trajectory: &Trajectory,
) -> Result<Option<Divergence>> {
    if reports.iter().all(|r| r.velocity.is_none()) {
        return Ok(None);
    }
    let dead = dead_reckoning(frames, reports)?;
    let poses: Vec<Pose> = trajectory.samples().iter().map(|s| s.pose).collect();
    Ok(Some(divergence(
        &poses,
        &dead,
        &DivergenceSettings::default(),
    )))
}

/// Writes poses with possibly repeated stamps as TUM (for evo).
fn write_samples_tum(path: &Path, samples: &[TrajectorySample]) -> Result<()> {
    let mut text = String::new();
    for s in samples {
        let t = s.pose.translation.vector;
        let q = s.pose.rotation.coords;
        text += &format!(
            "{}.{:09} {:.9} {:.9} {:.9} {:.9} {:.9} {:.9} {:.9}\n",
            s.stamp_ns / 1_000_000_000,
            s.stamp_ns % 1_000_000_000,
            t.x,
            t.y,
            t.z,
            q.x,
            q.y,
            q.z,
            q.w
        );
    }
    crate::outputs::write_text(path, &text)
}

/// A short Markdown report of `m`: the run, the skips by reason, the divergence check and
/// the errors.
fn write_report(path: &Path, m: &OdometryMetrics) -> Result<()> {
    let mut r = format!(
        "# Radar odometry: {}\n\n{} platform scans, {} detections; {:.2} ms a scan ({:.2} ms \
         with reading the input).\n\n",
        m.method, m.frames, m.detections, m.ms_per_frame, m.ms_per_frame_with_io
    );
    r += &format!("## Frames that kept their prior: {}\n\n", m.skipped);
    for (reason, n) in &m.skipped_by_reason {
        r += &format!("- {n}: {reason}\n");
    }
    r += "\n## Divergence from the Doppler dead reckoning\n\n";
    match &m.divergence {
        None => r += "Not checked (the method is the Doppler itself, or no scan has one).\n",
        Some(d) => {
            r += &format!(
                "Bound: over the last {} m of Doppler path, path length within {:.0} % + {} m \
                 and heading within {:.1} deg + {:.0} % of the Doppler's turn. {} frames \
                 flagged; worst {:.2} m and {:.2} deg.\n",
                d.settings.window_m,
                100.0 * d.settings.path_fraction,
                d.settings.path_slack_m,
                d.settings.heading_rad.to_degrees(),
                100.0 * d.settings.heading_fraction,
                d.flagged_frames.len(),
                d.worst_path_m,
                d.worst_heading_deg
            );
            if !d.flagged_frames.is_empty() {
                r += "**The estimate may have diverged at the flagged frames** (listed in \
                      metrics.json).\n";
            }
        }
    }
    r += "\n## Against the truth\n\n";
    match (&m.ate_m, &m.rpe_translation_m, &m.eval_error) {
        (Some(a), Some(p), _) => {
            r += &format!(
                "ATE RMSE {:.3} m (SE(3)-aligned, {} pairs); RPE RMSE {:.3} m per frame.\n",
                a.rmse, a.count, p.rmse
            )
        }
        (_, _, Some(e)) => r += &format!("Not computed: {e}\n"),
        _ => r += "No true trajectory given.\n",
    }
    crate::outputs::write_text(path, &r)
}

/// The ATE and RPE of `trajectory` (written at `tum`) against `truth`, with the charts in
/// `out/eval`, into `metrics`.
fn evaluate(
    trajectory: &Trajectory,
    tum: &Path,
    truth: &[TrajectorySample],
    out: &Path,
    metrics: &mut OdometryMetrics,
) -> Result<()> {
    let eval = out.join("eval");
    let job = |metric| EvalJob {
        metric,
        alignment: Alignment::Se3,
        max_diff_ns: 10_000_000,
    };
    let names = || [tum.display().to_string(), "the true trajectory".to_string()];
    let est = trajectory.samples();
    let ate = evaluate_trajectories(est, truth, names(), &job(Metric::Ate), Some(&eval))?;
    let rpe = evaluate_trajectories(est, truth, names(), &job(Metric::Rpe { delta: 1 }), None)?;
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
/// goes with the map as `radar`. Detections of a platform scan's earlier radars are moved
/// to the scan's time by its Doppler ego-motion first. The map's intensity is linear: where any detection's
/// intensity is negative the input's intensities are logarithmic (RCS in dBsm, SNR in dB),
/// and every one is written as `10^(I / 10)` (m^2 for an RCS); otherwise as read.
fn radar_map(
    frames: &[Frame],
    reports: &[FrameReport],
    trajectory: &Trajectory,
) -> Result<LabelledMap> {
    let logarithmic = frames
        .iter()
        .flat_map(|f| &f.detections)
        .any(|d| d.intensity < 0.0);
    let linear = |i: f64| {
        let v = if logarithmic { 10f64.powf(i / 10.0) } else { i };
        if v.is_finite() && v >= 0.0 {
            v as f32
        } else {
            f32::NAN
        }
    };
    let mut points = MapPoints::default();
    let poses: Vec<Pose> = trajectory.samples().iter().map(|s| s.pose).collect();
    for ((frame, report), pose) in frames.iter().zip(reports).zip(&poses) {
        let keep = |i: usize| report.is_static.as_ref().is_none_or(|s| s[i]);
        // A platform scan's earlier radars' detections, moved to the scan's time as the
        // odometry moved them.
        let mut detections = frame.detections.clone();
        if let Some(v) = report.velocity {
            compensate(&mut detections, v, report.yaw_rate.unwrap_or(0.0));
        }
        for (_, d) in detections.iter().enumerate().filter(|(i, _)| keep(*i)) {
            let p = pose * d.position;
            points.push(MapPoint {
                position: [p.x as f32, p.y as f32, p.z as f32],
                intensity: linear(d.intensity),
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
