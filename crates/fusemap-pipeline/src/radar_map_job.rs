//! The job behind `fusemap calibrate radar-map` (seed 000 sections III-V): pair radar
//! estimates with true positions by id (3-D truth beside 2-D radar estimates is first projected
//! into its workspace plane, eqs 9-17), choose the spline's `p` by cross-validation and the
//! break point of eq 30 unless one is given, evaluate the models over random divisions
//! (Table II), and write `metrics.json` with charts: the `p` curve (Fig. 7), test-residual
//! histograms per model (Fig. 8) and one division's spline residual vectors (Fig. 9). Each
//! model is also fitted on all pairs and written (`transforms.json`, and
//! `transform_<model>.txt` as a 4 x 4 matrix); with no divisions asked (`splits.count == 0`)
//! only those fits are made.

use crate::chart::{Chart, Ranges};
use crate::outputs::{write_json, write_matrix};
use crate::{PipelineError, Result};
use fusemap_io::points_csv::{PointSet, read_points_csv};
use fusemap_radar_lidar::evaluation::{ModelScore, Splits, evaluate};
use fusemap_radar_lidar::fitted_transform::FittedTransform;
use fusemap_radar_lidar::mapping::Model;
use fusemap_radar_lidar::p_choice::{PChoice, PSearch, choose_p};
use fusemap_radar_lidar::plane_projection::PlaneFrame;
use nalgebra::{SVector, Vector3};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;

/// The models a run evaluates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Models {
    Similarity,
    Affine,
    Tps,
    All,
}

/// What the job is asked to do.
#[derive(Debug, Clone, PartialEq)]
pub struct RadarMapJob {
    pub models: Models,
    pub splits: Splits,
    /// The spline's `p`; chosen by [`choose_p`] when `None`.
    pub p: Option<f64>,
    pub search: PSearch,
}

impl Default for RadarMapJob {
    fn default() -> Self {
        RadarMapJob {
            models: Models::All,
            splits: Splits::default(),
            p: None,
            search: PSearch::default(),
        }
    }
}

/// How `p` was set.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PReport {
    pub used: f64,
    /// The break point of eq 30 and the plain cross-validation minimum, when searched.
    pub break_point: Option<f64>,
    pub cv_minimum: Option<f64>,
    pub search_seconds: Option<f64>,
}

/// What the job measured.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RadarMapMetrics {
    pub pairs: usize,
    /// 2 or 3.
    pub dims: usize,
    /// True when 3-D truth was projected into its workspace plane.
    pub plane_projected: bool,
    /// Random divisions evaluated (0: the models were only fitted on all pairs).
    pub splits: usize,
    pub train_fraction: f64,
    pub p: Option<PReport>,
    /// Table II, metres (empty with no divisions).
    pub models: Vec<ModelScore>,
    /// Each model fitted on all pairs, as `transforms.json` holds them.
    pub fitted: Vec<FittedTransform>,
    pub evaluation_seconds: f64,
    /// Each chart's data ranges (x, y), by file name.
    pub charts: BTreeMap<String, Ranges>,
}

/// Runs the job on the radar estimates `radar` and truth `truth` (and the ground markers
/// `plane` for 3-D truth of 2-D estimates), writing into `out`.
pub fn radar_map(
    radar: &Path,
    truth: &Path,
    plane: Option<&Path>,
    job: &RadarMapJob,
    out: &Path,
) -> Result<RadarMapMetrics> {
    let r = read_points_csv(radar)?;
    let t = read_points_csv(truth)?;
    let paired: Vec<(Vec<f64>, Vec<f64>)> = r
        .points
        .iter()
        .filter_map(|(id, a)| {
            let b = t.points.iter().find(|(j, _)| j == id)?;
            Some((a.clone(), b.1.clone()))
        })
        .collect();
    let invalid = |m: String| PipelineError::Invalid(m);
    if paired.len() < r.points.len() {
        tracing::warn!(
            "{} of {} radar estimates have no true position with their id",
            r.points.len() - paired.len(),
            r.points.len()
        );
    }
    match (r.dims, t.dims) {
        (2, 3) => {
            let ground = match plane {
                Some(p) => read_points_csv(p)?,
                None => t.clone(),
            };
            let frame = PlaneFrame::fit(&vectors3(&ground, plane.unwrap_or(truth))?)?;
            let x = paired
                .iter()
                .map(|(a, _)| SVector::from_column_slice(a))
                .collect();
            let y = paired
                .iter()
                .map(|(_, b)| frame.project(&Vector3::from_column_slice(b)))
                .collect();
            run::<2>(x, y, true, job, out)
        }
        (2, 2) => run::<2>(to_vec(&paired, 0), to_vec(&paired, 1), false, job, out),
        (3, 3) => run::<3>(to_vec(&paired, 0), to_vec(&paired, 1), false, job, out),
        (a, b) => Err(invalid(format!(
            "{}: {a}-D radar estimates cannot map onto {b}-D truth in {}",
            radar.display(),
            truth.display()
        ))),
    }
}

/// The `side` (0 radar, 1 truth) of the pairs as vectors.
fn to_vec<const D: usize>(pairs: &[(Vec<f64>, Vec<f64>)], side: usize) -> Vec<SVector<f64, D>> {
    pairs
        .iter()
        .map(|p| SVector::from_column_slice(if side == 0 { &p.0 } else { &p.1 }))
        .collect()
}

/// The 3-D points of a set, or an error naming `path`.
fn vectors3(set: &PointSet, path: &Path) -> Result<Vec<Vector3<f64>>> {
    if set.dims != 3 {
        return Err(PipelineError::Invalid(format!(
            "{}: the ground markers must be 3-D",
            path.display()
        )));
    }
    Ok(set
        .points
        .iter()
        .map(|(_, v)| Vector3::from_column_slice(v))
        .collect())
}

fn run<const D: usize>(
    x: Vec<SVector<f64, D>>,
    y: Vec<SVector<f64, D>>,
    plane_projected: bool,
    job: &RadarMapJob,
    out: &Path,
) -> Result<RadarMapMetrics> {
    let staging = crate::staging::Staging::new(out, "calibrate radar-map")?;
    let out = &staging.dir().to_path_buf();
    let mut charts = BTreeMap::new();
    let wants_tps = matches!(job.models, Models::Tps | Models::All);
    let mut p_report = None;
    if wants_tps {
        let (used, searched) = match job.p {
            Some(p) => (p, None),
            None => {
                let start = std::time::Instant::now();
                let c = choose_p(&x, &y, &job.search)?;
                let secs = start.elapsed().as_secs_f64();
                charts.insert(
                    "p_choice.png".into(),
                    p_chart(&c, &out.join("p_choice.png"))?,
                );
                (c.break_point.q, Some((c, secs)))
            }
        };
        p_report = Some(PReport {
            used,
            break_point: searched.as_ref().map(|s| s.0.break_point.q),
            cv_minimum: searched.as_ref().map(|s| s.0.minimum),
            search_seconds: searched.as_ref().map(|s| s.1),
        });
    }
    let p = p_report.map_or(0.0, |r| r.used);
    let models: Vec<Model> = match job.models {
        Models::Similarity => vec![Model::Similarity],
        Models::Affine => vec![Model::Affine],
        Models::Tps => vec![Model::Tps(p)],
        Models::All => vec![Model::Similarity, Model::Affine, Model::Tps(p)],
    };
    let fitted = models
        .iter()
        .map(|m| FittedTransform::fit(*m, &x, &y))
        .collect::<std::result::Result<Vec<_>, _>>()?;
    for f in &fitted {
        write_matrix(
            &out.join(format!("transform_{}.txt", f.model)),
            &f.matrix_4x4,
        )?;
    }
    write_json(&out.join("transforms.json"), &fitted)?;
    let start = std::time::Instant::now();
    let scores = if job.splits.count == 0 {
        Vec::new()
    } else {
        evaluate(&x, &y, &models, &job.splits)?
    };
    let evaluation_seconds = start.elapsed().as_secs_f64();
    for s in &scores {
        let name = format!("histogram_{}.png", s.model.name());
        charts.insert(
            name.clone(),
            histogram(&s.test_residuals, &out.join(&name))?,
        );
    }
    if job.splits.count > 0 {
        let last = *models.last().unwrap_or(&Model::Affine);
        charts.insert(
            "residuals.png".into(),
            residual_vectors(&x, &y, last, &job.splits, &out.join("residuals.png"))?,
        );
    }
    let metrics = RadarMapMetrics {
        pairs: x.len(),
        dims: D,
        plane_projected,
        splits: job.splits.count,
        train_fraction: job.splits.train_fraction,
        p: p_report,
        models: scores,
        fitted,
        evaluation_seconds,
        charts,
    };
    write_json(&out.join("metrics.json"), &metrics)?;
    staging.commit()?;
    Ok(metrics)
}

/// Fig. 7: the median squared test error against `p` (blue dots), eq 30's fit (red), and the
/// break point (grey line).
fn p_chart(c: &PChoice, path: &Path) -> Result<Ranges> {
    let top = c.median_squared_error.iter().cloned().fold(0.0, f64::max);
    let mut chart = Chart::new(
        800,
        500,
        Ranges {
            x: [0.0, 1.0],
            y: [0.0, top * 1.05],
        },
    );
    let dots: Vec<(f64, f64)> = c
        .grid
        .iter()
        .copied()
        .zip(c.median_squared_error.iter().copied())
        .collect();
    chart.dots(&dots, 1, [40, 90, 200]);
    let fit: Vec<(f64, f64)> = c
        .grid
        .iter()
        .map(|&p| (p, c.break_point.value(p)))
        .collect();
    chart.line(&fit, [220, 30, 30]);
    let q = c.break_point.q;
    chart.line(&[(q, 0.0), (q, top)], [120, 120, 120]);
    let ranges = chart.ranges();
    chart.write(path)?;
    Ok(ranges)
}

/// Fig. 8: a histogram of test residuals (40 bins up to their 99th percentile).
fn histogram(r: &[f64], path: &Path) -> Result<Ranges> {
    let mut s = r.to_vec();
    s.sort_by(f64::total_cmp);
    let hi = s.get(s.len() * 99 / 100).copied().unwrap_or(1.0).max(1e-9);
    let bins = 40;
    let mut counts = vec![0usize; bins];
    for v in &s {
        counts[((v / hi * bins as f64) as usize).min(bins - 1)] += 1;
    }
    let top = *counts.iter().max().unwrap_or(&1) as f64;
    let mut chart = Chart::new(
        600,
        400,
        Ranges {
            x: [0.0, hi],
            y: [0.0, top * 1.05],
        },
    );
    for (k, &c) in counts.iter().enumerate() {
        let w = hi / bins as f64;
        chart.bar(k as f64 * w, (k as f64 + 0.9) * w, c as f64, [70, 110, 190]);
    }
    let ranges = chart.ranges();
    chart.write(path)?;
    Ok(ranges)
}

/// Fig. 9: one division's mapped estimates (blue: training, orange: test) joined to their
/// true positions (hollow grey), in the first two coordinates.
fn residual_vectors<const D: usize>(
    x: &[SVector<f64, D>],
    y: &[SVector<f64, D>],
    model: Model,
    splits: &Splits,
    path: &Path,
) -> Result<Ranges> {
    let (train, test) = splits.division(x.len(), 0);
    let xt: Vec<SVector<f64, D>> = train.iter().map(|&i| x[i]).collect();
    let yt: Vec<SVector<f64, D>> = train.iter().map(|&i| y[i]).collect();
    let fit = model.fit(&xt, &yt)?;
    let span = |k: usize| {
        let v = y.iter().map(|p| p[k]);
        let (lo, hi) = v.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), c| {
            (a.min(c), b.max(c))
        });
        let pad = 0.05 * (hi - lo);
        [lo - pad, hi + pad]
    };
    let mut chart = Chart::new(
        700,
        700,
        Ranges {
            x: span(0),
            y: span(1),
        },
    );
    for (ids, colour) in [(&train, [40, 90, 200]), (&test, [240, 140, 20])] {
        for &i in ids {
            let m = fit.map(&x[i]);
            chart.line(&[(m[0], m[1]), (y[i][0], y[i][1])], [60, 60, 60]);
            chart.dots(&[(y[i][0], y[i][1])], 2, [170, 170, 170]);
            chart.dots(&[(m[0], m[1])], 3, colour);
        }
    }
    let ranges = chart.ranges();
    chart.write(path)?;
    Ok(ranges)
}
