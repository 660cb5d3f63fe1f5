//! `fusemap register`: the rigid motion `T_target_source` taking one cloud onto another, by
//! the 3-D ICP of the odometry plug-in ([`fusemap_radar_odometry::icp3d`]: point-to-point,
//! Anderson-accelerated, or point-to-plane), after an optional voxel-grid filter of both
//! clouds (as Open3D's and small_gicp's examples downsample first). Either cloud may be PLY,
//! PCD, KITTI `.bin` or a fusemap map (`.glb`, `.mcap`).
//!
//! Outputs: `transform.txt` (the 4 x 4 matrix, one row a line, as Open3D and small_gicp print
//! it and `numpy.loadtxt` reads it), `transform.tum` (the same pose as one TUM line at time 0)
//! and `metrics.json` (fitness: the share of source points paired within the correspondence
//! distance; RMSE of the pairs; iterations; why it stopped). A run that stops at the
//! iteration cap, or pairs less than half the source, says so: a small RMSE over few pairs is
//! not a good fit.

use crate::assembly::voxel_filter::voxel_filter;
use crate::outputs::{pose_matrix, write_json, write_matrix};
use crate::{PipelineError, Result};
use fusemap_core::{Pose, Trajectory};
use fusemap_radar_odometry::icp3d::{Icp3dMethod, Icp3dSettings, icp_3d};
use nalgebra::{Matrix4, Point3, Rotation3, Translation3, UnitQuaternion};
use serde::Serialize;
use std::path::Path;
use std::time::Instant;

/// What `register` does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RegisterJob {
    pub method: Icp3dMethod,
    /// Voxel edge of the filter applied to both clouds, metres; none keeps every point.
    pub voxel_m: Option<f64>,
    pub max_correspondence_m: f64,
    pub max_iterations: usize,
    /// The starting `T_target_source`.
    pub initial: Pose,
}

/// The method named on the command line: `point-to-point`, `point-to-plane` or `gicp`.
pub fn method_named(name: &str) -> Result<Icp3dMethod> {
    match name {
        "point-to-point" => Ok(Icp3dMethod::PointToPoint),
        "point-to-plane" => Ok(Icp3dMethod::PointToPlane),
        "gicp" => Ok(Icp3dMethod::Gicp),
        other => Err(PipelineError::Invalid(format!(
            "--method {other}: expected point-to-point, point-to-plane or gicp"
        ))),
    }
}

/// What `register` found, as written to `metrics.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RegisterMetrics {
    pub method: String,
    /// `T_target_source`, row-major.
    pub transform: [[f64; 4]; 4],
    pub fitness: f64,
    pub rmse_m: f64,
    pub iterations: usize,
    /// `converged` (fitness and RMSE stopped changing) or `iteration cap`.
    pub stopped: String,
    /// Points registered, after the voxel filter.
    pub source_points: usize,
    pub target_points: usize,
    pub seconds: f64,
    /// What may make the result wrong, in words (empty when nothing was seen).
    pub warnings: Vec<String>,
}

/// Reads a 4 x 4 rigid transform written as four lines of four numbers (what `register`
/// writes). Refuses another shape, a last row other than `0 0 0 1`, or a rotation part that
/// is not a rotation (to 1e-6).
pub fn read_transform(path: &Path) -> Result<Pose> {
    let text = fusemap_io::input_file::read_text(path)?;
    let bad = |problem: String| PipelineError::Invalid(format!("{}: {problem}", path.display()));
    let values: Vec<f64> = text
        .split(|c: char| c.is_whitespace() || c == ',' || c == '[' || c == ']')
        .filter(|v| !v.is_empty())
        .map(|v| v.parse::<f64>().map_err(|e| bad(format!("'{v}': {e}"))))
        .collect::<Result<_>>()?;
    if values.len() != 16 || values.iter().any(|v| !v.is_finite()) {
        return Err(bad(format!(
            "{} finite numbers, a 4 x 4 matrix needs 16",
            values.iter().filter(|v| v.is_finite()).count()
        )));
    }
    let m = Matrix4::from_row_slice(&values);
    if (m.fixed_view::<1, 4>(3, 0) - nalgebra::RowVector4::new(0.0, 0.0, 0.0, 1.0)).norm() > 1e-9 {
        return Err(bad("the last row is not 0 0 0 1".into()));
    }
    let r = m.fixed_view::<3, 3>(0, 0).into_owned();
    if (r.transpose() * r - nalgebra::Matrix3::identity()).norm() > 1e-6 || r.determinant() < 0.0 {
        return Err(bad("the upper 3 x 3 is not a rotation".into()));
    }
    Ok(Pose::from_parts(
        Translation3::new(m[(0, 3)], m[(1, 3)], m[(2, 3)]),
        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r)),
    ))
}

/// Registers `source` onto `target` and writes the outputs into `out`.
pub fn run_register(
    source: &Path,
    target: &Path,
    job: &RegisterJob,
    out: &Path,
) -> Result<RegisterMetrics> {
    if !(job.max_correspondence_m.is_finite() && job.max_correspondence_m > 0.0) {
        return Err(PipelineError::Invalid(format!(
            "--max-distance {}: expected a positive length in metres",
            job.max_correspondence_m
        )));
    }
    if job.max_iterations == 0 {
        return Err(PipelineError::Invalid(
            "--max-iterations 0: at least one iteration is needed".into(),
        ));
    }
    let src = cloud_points(source, job.voxel_m)?;
    let dst = cloud_points(target, job.voxel_m)?;
    let staging = crate::staging::Staging::new(out, "register")?;
    let out = &staging.dir().to_path_buf();
    let settings = Icp3dSettings {
        method: job.method,
        max_correspondence_m: job.max_correspondence_m,
        max_iterations: job.max_iterations,
        ..Icp3dSettings::default()
    };
    let start = Instant::now();
    let fit = icp_3d(&src, &dst, job.initial, &settings).map_err(|e| {
        PipelineError::Invalid(format!(
            "{} onto {}: {e}",
            source.display(),
            target.display()
        ))
    })?;
    let seconds = start.elapsed().as_secs_f64();
    let capped = fit.iterations >= job.max_iterations;
    let mut warnings = Vec::new();
    if capped {
        warnings.push(format!(
            "stopped at the iteration cap ({}) with fitness and RMSE still changing: raise \
             --max-iterations or start nearer",
            job.max_iterations
        ));
    }
    if fit.fitness < 0.5 {
        warnings.push(format!(
            "only {:.0} % of the source points pair within {} m: the clouds may overlap little \
             or the start be far off, and a small RMSE over few pairs says little",
            100.0 * fit.fitness,
            job.max_correspondence_m
        ));
    }
    for w in &warnings {
        tracing::warn!("register: {w}");
    }
    let transform = pose_matrix(&fit.pose);
    write_matrix(&out.join("transform.txt"), &transform)?;
    let mut tum = Trajectory::new();
    tum.push(0, fit.pose)?;
    fusemap_io::tum::write_tum(&out.join("transform.tum"), &tum)?;
    let metrics = RegisterMetrics {
        method: match job.method {
            Icp3dMethod::PointToPoint => "point-to-point",
            Icp3dMethod::PointToPlane => "point-to-plane",
            Icp3dMethod::Gicp => "gicp",
        }
        .into(),
        transform,
        fitness: fit.fitness,
        rmse_m: fit.rmse_m,
        iterations: fit.iterations,
        stopped: if capped { "iteration cap" } else { "converged" }.into(),
        source_points: src.len(),
        target_points: dst.len(),
        seconds,
        warnings,
    };
    write_json(&out.join("metrics.json"), &metrics)?;
    staging.commit()?;
    Ok(metrics)
}

/// A cloud file's points, voxel-filtered when `voxel_m` is given.
fn cloud_points(path: &Path, voxel_m: Option<f64>) -> Result<Vec<Point3<f64>>> {
    let cloud = fusemap_io::read_cloud(path)?;
    let positions = match voxel_m {
        Some(v) => voxel_filter(cloud.positions(), v, &path.display().to_string())?.centroids,
        None => cloud.positions().to_vec(),
    };
    Ok(positions
        .iter()
        .map(|p| Point3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2])))
        .collect())
}
