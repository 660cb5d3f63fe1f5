//! The job behind `fusemap calibrate radar-board`: the extrinsic of a 2-D radar (range and
//! azimuth) against 3-D targets a LiDAR sees, from a CSV of target poses (one line a pose:
//! `id,radar_x_m,radar_y_m,lidar_x_m,lidar_y_m,lidar_z_m`, the radar's position of the target
//! in its plane and the LiDAR's 3-D one, `#` comments), as multi-sensor calibration toolboxes
//! export board detections. Fitted by [`fusemap_radar_lidar::board_extrinsic`] with the
//! deviations of each axis and the axes the layout leaves unfixed, warned, and priors for them.
//!
//! Outputs: `transform.txt` (`T_radar_lidar` as a 4 x 4 matrix, LiDAR points into the radar
//! frame) and `metrics.json` (the pose, its deviations with and without the priors, the axes
//! the targets leave unfixed, the residuals and the warnings).

use crate::outputs::{pose_matrix, write_json, write_matrix};
use crate::{PipelineError, Result};
use fusemap_core::Pose;
use fusemap_io::points_csv::read_id_table;
pub use fusemap_radar_lidar::board_extrinsic::{Axis, AxisPrior, MeasurementNoise};
use fusemap_radar_lidar::board_extrinsic::{FixedBounds, board_extrinsic};
use fusemap_radar_lidar::range_azimuth::RangeAzimuth;
use nalgebra::Point3;
use serde::Serialize;
use std::path::Path;

/// What the job is asked to do.
#[derive(Debug, Clone, PartialEq)]
pub struct RadarBoardJob {
    /// The starting `T_radar_lidar` (a tape measure's; the fit needs one within the basin
    /// a range-only elevation allows).
    pub initial: Pose,
    pub noise: MeasurementNoise,
    pub priors: Vec<AxisPrior>,
    pub bounds: FixedBounds,
}

impl Default for RadarBoardJob {
    fn default() -> Self {
        RadarBoardJob {
            initial: Pose::identity(),
            noise: MeasurementNoise::default(),
            priors: Vec::new(),
            bounds: FixedBounds::default(),
        }
    }
}

/// Deviations of the six axes: x, y, z (metres), roll, pitch, yaw (degrees, about the
/// radar's x, y, z).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AxisDeviations {
    pub translation_m: [f64; 3],
    pub rotation_deg: [f64; 3],
}

impl AxisDeviations {
    fn of(sd: &[f64; 6]) -> Self {
        AxisDeviations {
            translation_m: [sd[0], sd[1], sd[2]],
            rotation_deg: [sd[3].to_degrees(), sd[4].to_degrees(), sd[5].to_degrees()],
        }
    }
}

/// What the job found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RadarBoardMetrics {
    pub targets: usize,
    /// `T_radar_lidar`, row by row.
    pub transform: [[f64; 4]; 4],
    pub translation_m: [f64; 3],
    /// Roll, pitch, yaw (x-y-z Euler angles), degrees.
    pub rotation_deg: [f64; 3],
    /// The deviations the targets alone give, and with the priors.
    pub targets_sd: AxisDeviations,
    pub sd: AxisDeviations,
    pub unfixed: Vec<Axis>,
    pub priors: Vec<AxisPrior>,
    pub rms_range_m: f64,
    pub rms_azimuth_deg: f64,
    pub variance_factor: f64,
    pub residuals_m: Vec<f64>,
    pub warnings: Vec<String>,
}

/// Runs the job on the target poses in `pairs`, writing into `out`.
pub fn radar_board(pairs: &Path, job: &RadarBoardJob, out: &Path) -> Result<RadarBoardMetrics> {
    let (lidar, radar) = read_board_pairs(pairs)?;
    let fit = board_extrinsic(
        &lidar,
        &radar,
        job.initial,
        job.noise,
        &job.priors,
        job.bounds,
    )
    .map_err(|e| PipelineError::Invalid(format!("{}: {e}", pairs.display())))?;
    let mut warnings = Vec::new();
    let unfixed = Axis::ALL
        .iter()
        .zip(fit.targets_sd)
        .filter(|(a, _)| fit.unfixed.contains(a));
    for (axis, sd) in unfixed {
        let (sd, unit) = if axis.is_rotation() {
            (sd.to_degrees(), "deg")
        } else {
            (sd, "m")
        };
        warnings.push(if job.priors.iter().any(|p| p.axis == *axis) {
            format!(
                "{} is held by its prior only: the targets fix it to +-{sd:.3} {unit}",
                axis.name()
            )
        } else {
            format!(
                "{} is not fixed by the targets (+-{sd:.3} {unit}; a layout at one height fixes \
                 neither roll, pitch nor z): its value is the start's, give a prior \
                 (--prior {}=VALUE:SIGMA) or targets at several heights",
                axis.name(),
                axis.name()
            )
        });
    }
    if fit.variance_factor > 4.0 {
        warnings.push(format!(
            "the residuals are {:.1} times the given noise: a wrong pairing, a moved target or \
             a start in the wrong basin",
            fit.variance_factor.sqrt()
        ));
    }
    for w in &warnings {
        tracing::warn!("calibrate radar-board: {w}");
    }
    let staging = crate::staging::Staging::new(out, "calibrate radar-board")?;
    let out = &staging.dir().to_path_buf();
    let transform = pose_matrix(&fit.pose);
    write_matrix(&out.join("transform.txt"), &transform)?;
    let (roll, pitch, yaw) = fit.pose.rotation.euler_angles();
    let t = fit.pose.translation.vector;
    let metrics = RadarBoardMetrics {
        targets: lidar.len(),
        transform,
        translation_m: [t.x, t.y, t.z],
        rotation_deg: [roll.to_degrees(), pitch.to_degrees(), yaw.to_degrees()],
        targets_sd: AxisDeviations::of(&fit.targets_sd),
        sd: AxisDeviations::of(&fit.sd),
        unfixed: fit.unfixed.clone(),
        priors: job.priors.clone(),
        rms_range_m: fit.rms_range_m,
        rms_azimuth_deg: fit.rms_azimuth_rad.to_degrees(),
        variance_factor: fit.variance_factor,
        residuals_m: fit.residuals_m.clone(),
        warnings,
    };
    write_json(&out.join("metrics.json"), &metrics)?;
    staging.commit()?;
    Ok(metrics)
}

/// The LiDAR targets and the radar's range and azimuth of each, from the pose CSV.
fn read_board_pairs(path: &Path) -> Result<(Vec<Point3<f64>>, Vec<RangeAzimuth>)> {
    const HEADER: [&str; 6] = [
        "id",
        "radar_x_m",
        "radar_y_m",
        "lidar_x_m",
        "lidar_y_m",
        "lidar_z_m",
    ];
    let (_, rows) = read_id_table(path, &[&HEADER])?;
    let (mut lidar, mut radar) = (Vec::new(), Vec::new());
    for (id, v) in rows {
        let range = v[0].hypot(v[1]);
        if range == 0.0 {
            return Err(PipelineError::Invalid(format!(
                "{}: target {id}: the radar sees it at its own origin",
                path.display()
            )));
        }
        radar.push(RangeAzimuth {
            range_m: range,
            azimuth_rad: v[1].atan2(v[0]),
        });
        lidar.push(Point3::new(v[2], v[3], v[4]));
    }
    Ok((lidar, radar))
}
