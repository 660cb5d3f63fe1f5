//! Per-point reprojection errors in U (columns) and V (rows), as seed 002's Tables 1-2 report
//! them, with their means of absolute values and the RMS distance.

use crate::Pair;
use nalgebra::{Point2, Point3};
use serde::Serialize;

/// Errors of one pair, pixels (projected minus observed).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PointError {
    pub u: f64,
    pub v: f64,
}

/// The report of a fit over check pairs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Reprojection {
    pub points: Vec<Option<PointError>>,
    pub mean_abs_u: f64,
    pub mean_abs_v: f64,
    pub rms: f64,
    /// Pairs the fit puts behind the camera (left out of the means).
    pub behind: usize,
}

/// Reprojects every pair with `project` and summarises the errors.
pub fn reprojection(
    pairs: &[Pair],
    project: impl Fn(&Point3<f64>) -> Option<Point2<f64>>,
) -> Reprojection {
    let points: Vec<Option<PointError>> = pairs
        .iter()
        .map(|p| {
            project(&p.point).map(|px| PointError {
                u: px.x - p.pixel.x,
                v: px.y - p.pixel.y,
            })
        })
        .collect();
    let seen: Vec<&PointError> = points.iter().flatten().collect();
    let n = seen.len().max(1) as f64;
    Reprojection {
        mean_abs_u: seen.iter().map(|e| e.u.abs()).sum::<f64>() / n,
        mean_abs_v: seen.iter().map(|e| e.v.abs()).sum::<f64>() / n,
        rms: (seen.iter().map(|e| e.u * e.u + e.v * e.v).sum::<f64>() / n).sqrt(),
        behind: points.len() - seen.len(),
        points,
    }
}
