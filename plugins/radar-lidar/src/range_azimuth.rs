//! The 6-DoF radar-LiDAR extrinsic for a radar that measures range and azimuth but no
//! elevation (after Persic et al. 2019 and Domhof et al. 2019): each reflector's LiDAR
//! position `l_i` is moved into the radar frame, `p = T l_i`, and projected onto the radar's
//! range-azimuth plane keeping its range and azimuth, `(|p| cos phi, |p| sin phi)` with
//! `phi = atan2(p_y, p_x)`; Levenberg-Marquardt over the pose (rotation vector, translation)
//! minimises the distance of that projection from the measurement `(r cos theta, r sin theta)`.
//! The elevation reaches the fit only through the range, so reflectors at several heights
//! and a starting pose are needed.

use fusemap_core::least_squares::levenberg_marquardt;
use fusemap_core::pose_vector::{params_of, pose_of};
use fusemap_core::{CoreError, Pose, Result};
use nalgebra::{DVector, Point3};

/// A reflector as a 2-D radar sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RangeAzimuth {
    pub range_m: f64,
    /// Radians, counter-clockwise from the radar's x axis (x forward, y left).
    pub azimuth_rad: f64,
}

/// The fitted `T_radar_lidar` and each reflector's remaining distance, metres.
#[derive(Debug, Clone, PartialEq)]
pub struct RangeAzimuthFit {
    pub pose: Pose,
    pub residuals_m: Vec<f64>,
}

/// The range-azimuth plane offsets of each reflector at `pose`, two per reflector.
fn offsets(pose: &Pose, lidar: &[Point3<f64>], radar: &[RangeAzimuth]) -> DVector<f64> {
    DVector::from_iterator(
        2 * lidar.len(),
        lidar.iter().zip(radar).flat_map(|(l, m)| {
            let p = pose * l;
            let (range, phi) = (p.coords.norm(), p.y.atan2(p.x));
            [
                range * phi.cos() - m.range_m * m.azimuth_rad.cos(),
                range * phi.sin() - m.range_m * m.azimuth_rad.sin(),
            ]
        }),
    )
}

/// Refuses unequal counts, fewer than `at_least` targets, non-finite values and ranges that
/// are not positive.
pub fn check_measurements(
    lidar: &[Point3<f64>],
    radar: &[RangeAzimuth],
    at_least: usize,
) -> Result<()> {
    const WHAT: &str = "range-azimuth extrinsic";
    if lidar.len() != radar.len() || lidar.len() < at_least {
        return Err(CoreError::invalid(
            WHAT,
            format!(
                "{} LiDAR targets and {} radar measurements: equal counts of at least {at_least} needed",
                lidar.len(),
                radar.len()
            ),
        ));
    }
    let finite = lidar.iter().all(|l| l.coords.iter().all(|v| v.is_finite()))
        && radar
            .iter()
            .all(|m| m.range_m.is_finite() && m.azimuth_rad.is_finite() && m.range_m > 0.0);
    if !finite {
        return Err(CoreError::invalid(
            WHAT,
            "a position or measurement is not finite (or a range is not positive)",
        ));
    }
    Ok(())
}

/// Fits `T_radar_lidar` from `initial`. Fails for fewer than 3 reflectors, unequal counts or
/// non-finite values.
pub fn range_azimuth_extrinsic(
    lidar: &[Point3<f64>],
    radar: &[RangeAzimuth],
    initial: Pose,
) -> Result<RangeAzimuthFit> {
    check_measurements(lidar, radar, 3)?;
    let p = levenberg_marquardt(params_of(&initial), |p| offsets(&pose_of(p), lidar, radar));
    let pose = pose_of(&p);
    Ok(RangeAzimuthFit {
        pose,
        residuals_m: offset_lengths(&pose, lidar, radar),
    })
}

/// Each target's distance from its measurement in the radar's range-azimuth plane at `pose`.
pub fn offset_lengths(pose: &Pose, lidar: &[Point3<f64>], radar: &[RangeAzimuth]) -> Vec<f64> {
    offsets(pose, lidar, radar)
        .as_slice()
        .chunks(2)
        .map(|c| c[0].hypot(c[1]))
        .collect()
}
