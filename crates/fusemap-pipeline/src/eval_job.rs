//! The jobs behind `fusemap eval ate` and `fusemap eval rpe`: read an estimated and a
//! reference trajectory (TUM, or KITTI odometry poses), pair them by time, align the estimate
//! and report the absolute or relative pose error as evo does
//! (`fusemap_radar_odometry::trajectory_error`), with `metrics.json`, a top view of both
//! trajectories and a plot of the error over time when an output directory is given.

use crate::chart::{Chart, Ranges};
use crate::outputs::write_json;
use crate::{PipelineError, Result};
use fusemap_core::TrajectorySample;
use fusemap_radar_odometry::trajectory_error::{
    Alignment, ErrorStats, aligned, ape, associate, rpe, umeyama,
};
use serde::Serialize;
use std::path::Path;

/// Which error.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Metric {
    /// Absolute pose error, translation part.
    Ate,
    /// Relative pose error over pairs `delta` poses apart.
    Rpe { delta: usize },
}

/// What to evaluate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EvalJob {
    pub metric: Metric,
    pub alignment: Alignment,
    /// Poses pair when their stamps are at most this far apart, nanoseconds (evo: 10 ms).
    pub max_diff_ns: u64,
}

/// What the evaluation found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EvalMetrics {
    pub metric: Metric,
    pub estimate: String,
    pub reference: String,
    pub alignment: Alignment,
    /// Scale of a Sim(3) alignment (1 otherwise).
    pub scale: f64,
    pub pairs: usize,
    /// Errors of the translation part, metres.
    pub translation_m: ErrorStats,
    /// Errors of the rotation part (RPE only), degrees.
    pub rotation_deg: Option<ErrorStats>,
    /// Chart ranges, metres (top view) and seconds against metres (error over time).
    pub charts: Option<[Ranges; 2]>,
}

/// Reads a trajectory's poses: a CSV of planar poses (`.csv`, [`crate::truth_csv`]), KITTI
/// odometry poses when its first line holds twelve numbers, TUM otherwise. Repeated stamps
/// are kept, as evo keeps them.
pub fn read_trajectory(path: &Path) -> Result<Vec<TrajectorySample>> {
    if path.extension().is_some_and(|x| x == "csv") {
        return crate::truth_csv::read_truth_csv(path);
    }
    let text = fusemap_io::input_file::read_text(path)?;
    let first = text
        .lines()
        .map(str::trim)
        .find(|l| !l.is_empty() && !l.starts_with('#'));
    Ok(match first.map(|l| l.split_whitespace().count()) {
        Some(12) => fusemap_io::kitti::read_kitti_poses(path)?
            .samples()
            .to_vec(),
        _ => fusemap_io::tum::read_tum_samples(path)?,
    })
}

/// Evaluates `estimate` against `reference`; writes `metrics.json`, `trajectory.png` and
/// `error.png` into `out` when given.
pub fn evaluate(
    estimate: &Path,
    reference: &Path,
    job: &EvalJob,
    out: Option<&Path>,
) -> Result<EvalMetrics> {
    let (est, gt) = (read_trajectory(estimate)?, read_trajectory(reference)?);
    let names = [estimate, reference].map(|p| p.display().to_string());
    evaluate_trajectories(&est, &gt, names, job, out)
}

/// [`evaluate`] on trajectories already read; `names` (estimate, reference) name them in the
/// metrics and in errors.
pub fn evaluate_trajectories(
    est: &[TrajectorySample],
    gt: &[TrajectorySample],
    [estimate, reference]: [String; 2],
    job: &EvalJob,
    out: Option<&Path>,
) -> Result<EvalMetrics> {
    let named = |e: fusemap_core::CoreError| {
        PipelineError::Invalid(format!("{estimate} against {reference}: {e}"))
    };
    let a = associate(gt, est, job.max_diff_ns, 3).map_err(named)?;
    let (_, scale) = umeyama(&a, job.alignment).map_err(named)?;
    let (translation, rotation, times) = match job.metric {
        Metric::Ate => (
            ape(&a, job.alignment).map_err(named)?,
            None,
            a.stamps_ns.clone(),
        ),
        Metric::Rpe { delta } => {
            let (t, r) = rpe(&a, job.alignment, delta).map_err(named)?;
            let times = a.stamps_ns.iter().step_by(delta).skip(1).copied().collect();
            (t, Some(r), times)
        }
    };
    if let Some(k) = translation.iter().position(|e| !e.is_finite()) {
        return Err(PipelineError::Invalid(format!(
            "{estimate} against {reference}: the error of pair {k} is not finite (a coordinate \
             too large to square, metres): no statistics can be given"
        )));
    }
    let mut metrics = EvalMetrics {
        metric: job.metric,
        estimate,
        reference,
        alignment: job.alignment,
        scale,
        pairs: a.reference.len(),
        translation_m: ErrorStats::of(&translation)?,
        rotation_deg: rotation.as_deref().map(ErrorStats::of).transpose()?,
        charts: None,
    };
    if let Some(out) = out {
        let staging = crate::staging::Staging::new(
            out,
            match job.metric {
                Metric::Ate => "eval ate",
                Metric::Rpe { .. } => "eval rpe",
            },
        )?;
        let out = &staging.dir().to_path_buf();
        let moved = aligned(&a, job.alignment)?;
        let xy = |p: &fusemap_core::Pose| (p.translation.x, p.translation.y);
        let truth: Vec<(f64, f64)> = a.reference.iter().map(xy).collect();
        let track: Vec<(f64, f64)> = moved.iter().map(xy).collect();
        let top = plot_top_view(&truth, &track, &out.join("trajectory.png"))?;
        let t0 = times.first().copied().unwrap_or(0);
        let series: Vec<(f64, f64)> = times
            .iter()
            .zip(&translation)
            .map(|(t, e)| ((t - t0) as f64 * 1e-9, *e))
            .collect();
        let over_time = plot_series(&series, &out.join("error.png"))?;
        metrics.charts = Some([top, over_time]);
        write_json(&out.join("metrics.json"), &metrics)?;
        staging.commit()?;
    }
    Ok(metrics)
}

/// Top view: the reference in grey, the aligned estimate in blue, on equal axes.
fn plot_top_view(truth: &[(f64, f64)], track: &[(f64, f64)], path: &Path) -> Result<Ranges> {
    let all = truth.iter().chain(track);
    let (mut lo, mut hi) = ((f64::MAX, f64::MAX), (f64::MIN, f64::MIN));
    for &(x, y) in all {
        (lo, hi) = ((lo.0.min(x), lo.1.min(y)), (hi.0.max(x), hi.1.max(y)));
    }
    let half = 0.55 * (hi.0 - lo.0).max(hi.1 - lo.1).max(1e-3);
    let c = (0.5 * (lo.0 + hi.0), 0.5 * (lo.1 + hi.1));
    let mut chart = Chart::new(
        700,
        700,
        Ranges {
            x: [c.0 - half, c.0 + half],
            y: [c.1 - half, c.1 + half],
        },
    );
    chart.line(truth, [150, 150, 150]);
    chart.line(track, [30, 90, 200]);
    let ranges = chart.ranges();
    chart.write(path)?;
    Ok(ranges)
}

/// The error over time, red.
fn plot_series(series: &[(f64, f64)], path: &Path) -> Result<Ranges> {
    let x1 = series.last().map_or(1.0, |p| p.0);
    let top = series.iter().map(|p| p.1).fold(0.0, f64::max);
    let mut chart = Chart::new(
        800,
        400,
        Ranges {
            x: [0.0, x1],
            y: [0.0, 1.05 * top],
        },
    );
    chart.line(series, [200, 40, 40]);
    let ranges = chart.ranges();
    chart.write(path)?;
    Ok(ranges)
}
