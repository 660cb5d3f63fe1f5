//! Station registration: the stations' scans, placed by their first pose estimates, are
//! refined one after another by point-to-plane ICP (Chen and Medioni 1992, the odometry
//! crate's [`icp_3d`]) onto the union of the stations already placed. Both clouds are
//! voxel-filtered first, which evens out the LiDAR's dense near returns and keeps ICP fast.
//! A fit is refused, and the station keeps its first estimate, when it pairs fewer than
//! `min_fitness` of the station's points, or when it does not bring the pairs closer: their
//! RMS distance (to the nearest target point within the correspondence distance) must fall by at
//! least `min_improvement` of its value at the first estimate, measured along the target's
//! normals (so sliding along a surface does not count). Both guard against the same
//! failure: shared surfaces that do not fix every direction (a thin overlap from a
//! narrow-field LiDAR turned by most of its field; walls and floor seen from two spots of one
//! room) leave ICP free to slide along them, and it then moves a good estimate away without
//! bringing the scans any closer.

use super::neighbours::Neighbours;
use super::normals::{Normal, estimate_normals};
use super::voxel_filter::voxel_filter;
use crate::{PipelineError, Result};
use fusemap_core::Pose;
use fusemap_radar_odometry::icp3d::{Icp3dMethod, Icp3dSettings, icp_3d};
use nalgebra::Point3;
use rayon::prelude::*;
use serde::Serialize;

/// How one station's pose was refined.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StationFit {
    pub station: usize,
    pub fitness: f64,
    pub rmse_m: f64,
    pub iterations: usize,
    /// How far the refinement moved the station: rotation in degrees, translation in metres.
    pub moved_deg: f64,
    pub moved_m: f64,
    /// Why the fit was not kept (too little overlap, or pairs that do not fix the motion);
    /// `None` when it was.
    pub refused: Option<String>,
}

/// ICP settings of the refinement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RegistrationSettings {
    pub voxel_m: f64,
    pub max_correspondence_m: f64,
    pub max_iterations: usize,
    /// Least share of the station's points that must pair for the fit to be kept.
    pub min_fitness: f64,
    /// Least relative fall of the pairs' RMS distance for the fit to be kept.
    pub min_improvement: f64,
}

/// The RMS point-to-plane distance of `source` moved by `pose` to its nearest `target` points
/// within `max_d` (along each target point's normal, so sliding along a surface does not
/// count); `None` when nothing pairs.
fn pair_rmse(
    source: &[Point3<f64>],
    target: &Neighbours,
    normals: &[Normal],
    pose: &Pose,
    max_d: f64,
) -> Option<f64> {
    let (sum, n) = source
        .par_iter()
        .filter_map(|p| {
            let q = pose * p;
            let near = target.nearest(&[q.x as f32, q.y as f32, q.z as f32], 1);
            let &(j, d2) = near.first()?;
            if f64::from(d2) > max_d * max_d {
                return None;
            }
            let t = Point3::from(target.points()[j].map(f64::from));
            let n = nalgebra::Vector3::from(normals[j].normal.map(f64::from));
            Some((q - t).dot(&n).powi(2))
        })
        .fold(|| (0.0, 0usize), |(s, n), d| (s + d, n + 1))
        .reduce(|| (0.0, 0), |a, b| (a.0 + b.0, a.1 + b.1));
    (n > 0).then(|| (sum / n as f64).sqrt())
}

/// Refines `poses` (`T_map_sensor` of each scan, the first held fixed) so that each scan of
/// `scans` (points in its sensor frame) lies on the scans before it.
pub fn register_stations(
    scans: &[&[[f32; 3]]],
    poses: &mut [Pose],
    s: &RegistrationSettings,
) -> Result<Vec<StationFit>> {
    if scans.len() != poses.len() {
        return Err(PipelineError::Invalid(format!(
            "station registration: {} scans but {} poses",
            scans.len(),
            poses.len()
        )));
    }
    let thin = |k: usize| -> Result<Vec<Point3<f64>>> {
        let v = voxel_filter(scans[k], s.voxel_m, &format!("station {k}"))?;
        Ok(v.centroids
            .iter()
            .map(|p| Point3::from(p.map(f64::from)))
            .collect())
    };
    let settings = Icp3dSettings {
        method: Icp3dMethod::PointToPlane,
        max_correspondence_m: s.max_correspondence_m,
        max_iterations: s.max_iterations,
        ..Icp3dSettings::default()
    };
    let mut target: Vec<Point3<f64>> = match scans.first() {
        Some(_) => thin(0)?.iter().map(|p| poses[0] * p).collect(),
        None => return Ok(Vec::new()),
    };
    let mut fits = Vec::new();
    for (k, pose) in poses.iter_mut().enumerate().skip(1) {
        let source = thin(k)?;
        let fit = match icp_3d(&source, &target, *pose, &settings) {
            Ok(fit) => fit,
            Err(e) => {
                tracing::warn!("station {k} keeps its first pose: {e}");
                fits.push(StationFit {
                    station: k,
                    fitness: 0.0,
                    rmse_m: 0.0,
                    iterations: 0,
                    moved_deg: 0.0,
                    moved_m: 0.0,
                    refused: Some(e.to_string()),
                });
                target.extend(source.iter().map(|p| *pose * p));
                continue;
            }
        };
        let moved = pose.inverse() * fit.pose;
        let placed: Vec<[f32; 3]> = target
            .iter()
            .map(|p| [p.x as f32, p.y as f32, p.z as f32])
            .collect();
        let tree = Neighbours::new(&placed, "the stations before")?;
        let normals = estimate_normals(&tree, 10, 0.0, |_| [0.0; 3]);
        let before = pair_rmse(&source, &tree, &normals, pose, s.max_correspondence_m);
        let after = pair_rmse(&source, &tree, &normals, &fit.pose, s.max_correspondence_m);
        let refused = if fit.fitness < s.min_fitness {
            Some(format!(
                "only {:.0} % of its points overlap the stations before it (at least {:.0} % \
                 needed)",
                fit.fitness * 100.0,
                s.min_fitness * 100.0
            ))
        } else {
            match (before, after) {
                (Some(b), Some(a)) if a > b * (1.0 - s.min_improvement) => Some(format!(
                    "the fit brings its pairs from {:.1} to {:.1} mm RMS, less than {:.0} % closer",
                    b * 1e3,
                    a * 1e3,
                    s.min_improvement * 100.0
                )),
                _ => None,
            }
        };
        if let Some(why) = &refused {
            tracing::warn!("station {k} keeps its first pose: {why}");
        } else {
            *pose = fit.pose;
        }
        fits.push(StationFit {
            station: k,
            fitness: fit.fitness,
            rmse_m: fit.rmse_m,
            iterations: fit.iterations,
            moved_deg: moved.rotation.angle().to_degrees(),
            moved_m: moved.translation.vector.norm(),
            refused,
        });
        target.extend(source.iter().map(|p| *pose * p));
    }
    Ok(fits)
}
