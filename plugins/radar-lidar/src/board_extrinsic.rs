//! The range-azimuth extrinsic ([`crate::range_azimuth`]) as a calibration a user can trust:
//! how well the targets fix each axis, which axes they leave unfixed, and priors for those
//! (a measured mounting height, a level mount).
//!
//! A radar that measures range and azimuth sees a target's height only through its range, so
//! a layout whose targets sit at one height near the radar's plane fixes neither roll, pitch
//! nor the height: their deviations come out large or infinite, and the fit lands wherever
//! its start was.
//!
//! Each target gives two residuals, its range and its azimuth error at the pose, each over
//! its noise (`sigma_r`, `sigma_theta`: a target's cross-range error grows with its range, so
//! Cartesian offsets would weigh far targets as near ones and understate the deviations).
//! The fit runs twice. First on the targets alone: its residuals give the variance factor
//! `s^2 = sum r_i^2 / (2 n - 6)` (1 when the noise is as given) and its Jacobian the
//! deviations the targets alone give each axis (`s^2 (J^T J)^-1`,
//! [`fusemap_core::least_squares::deviations`]), about and along the radar's own axes (x
//! forward, y left, z up). Axes over the bounds are reported as unfixed. Then, with priors,
//! on the residuals over `s` and one residual `(a(T) - a_0) / sigma_a` per prior, whose
//! deviations are those of that whitened system.

use crate::range_azimuth::{RangeAzimuth, check_measurements, offset_lengths};
use fusemap_core::least_squares::{deviations, jacobian, levenberg_marquardt};
use fusemap_core::pose_vector::{params_of, pose_of};
use fusemap_core::{CoreError, Pose, Result};
use nalgebra::{DVector, Point3, Translation3, UnitQuaternion, Vector3};
use serde::Serialize;

/// An axis of `T_radar_lidar`: the LiDAR origin along the radar's x, y, z, or the rotation's
/// roll, pitch and yaw (nalgebra's x-y-z Euler angles).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    X,
    Y,
    Z,
    Roll,
    Pitch,
    Yaw,
}

impl Axis {
    pub const ALL: [Axis; 6] = [
        Axis::X,
        Axis::Y,
        Axis::Z,
        Axis::Roll,
        Axis::Pitch,
        Axis::Yaw,
    ];

    /// The axis named `x`, `y`, `z`, `roll`, `pitch` or `yaw`.
    pub fn named(name: &str) -> Option<Axis> {
        Axis::ALL.into_iter().find(|a| a.name() == name)
    }

    pub fn name(self) -> &'static str {
        match self {
            Axis::X => "x",
            Axis::Y => "y",
            Axis::Z => "z",
            Axis::Roll => "roll",
            Axis::Pitch => "pitch",
            Axis::Yaw => "yaw",
        }
    }

    /// Rotations in radians, translations in metres.
    pub fn is_rotation(self) -> bool {
        matches!(self, Axis::Roll | Axis::Pitch | Axis::Yaw)
    }

    /// The axis's value in `pose`.
    fn of(self, pose: &Pose) -> f64 {
        let (roll, pitch, yaw) = pose.rotation.euler_angles();
        let t = pose.translation.vector;
        match self {
            Axis::X => t.x,
            Axis::Y => t.y,
            Axis::Z => t.z,
            Axis::Roll => roll,
            Axis::Pitch => pitch,
            Axis::Yaw => yaw,
        }
    }
}

/// What an axis is believed to be before the fit: `value` with standard deviation `sigma`
/// (metres or radians).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AxisPrior {
    pub axis: Axis,
    pub value: f64,
    pub sigma: f64,
}

/// The radar's measurement noise, one standard deviation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MeasurementNoise {
    pub range_m: f64,
    pub azimuth_rad: f64,
}

impl Default for MeasurementNoise {
    /// 5 cm and 1 deg: an automotive or board-calibration radar's figures. Only their ratio
    /// shapes the fit; the variance factor scales the deviations to the noise the data show.
    fn default() -> Self {
        MeasurementNoise {
            range_m: 0.05,
            azimuth_rad: 1f64.to_radians(),
        }
    }
}

/// When an axis counts as unfixed by the targets: deviations over these.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FixedBounds {
    pub translation_m: f64,
    pub rotation_rad: f64,
}

impl Default for FixedBounds {
    /// 5 cm and 2 deg: 29 boards 2-8 m out over +-60 deg and +-1 m of height fix roll and
    /// pitch to about a degree with 0.5 deg of azimuth noise; within 3 cm of one height,
    /// 3-4 deg and the height to 16 cm (the tests' layouts).
    fn default() -> Self {
        FixedBounds {
            translation_m: 0.05,
            rotation_rad: 2f64.to_radians(),
        }
    }
}

/// The calibrated `T_radar_lidar`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BoardFit {
    #[serde(skip)]
    pub pose: Pose,
    /// Each target's remaining offset in the radar's plane, metres.
    pub residuals_m: Vec<f64>,
    /// The RMS range and azimuth errors of the fit on the targets alone (metres, radians).
    pub rms_range_m: f64,
    pub rms_azimuth_rad: f64,
    /// `s^2`: the residuals' variance over the given noise's (1 when it is as given).
    pub variance_factor: f64,
    /// Deviations along x, y, z (metres) and about x, y, z (radians) from the targets alone;
    /// infinite where they do not fix the axis.
    pub targets_sd: [f64; 6],
    /// The same with the priors.
    pub sd: [f64; 6],
    /// Axes whose targets-alone deviation exceeds the bounds.
    pub unfixed: Vec<Axis>,
}

/// Fits `T_radar_lidar` from `initial` to the `lidar` targets and the `radar` measurements
/// of them, with `priors`. Fails for fewer than 4 targets (the noise needs more offsets
/// than parameters), unequal counts, non-finite values, or a non-positive prior sigma.
pub fn board_extrinsic(
    lidar: &[Point3<f64>],
    radar: &[RangeAzimuth],
    initial: Pose,
    noise: MeasurementNoise,
    priors: &[AxisPrior],
    bounds: FixedBounds,
) -> Result<BoardFit> {
    const WHAT: &str = "range-azimuth extrinsic";
    // Four targets at least: the noise needs more residuals than parameters.
    check_measurements(lidar, radar, 4)?;
    let positive = |v: f64| v > 0.0 && v.is_finite();
    if !(positive(noise.range_m) && positive(noise.azimuth_rad)) {
        return Err(CoreError::invalid(
            WHAT,
            "the range and azimuth noise must be positive",
        ));
    }
    if let Some(p) = priors
        .iter()
        .find(|p| !(positive(p.sigma) && p.value.is_finite()))
    {
        return Err(CoreError::invalid(
            WHAT,
            format!(
                "the prior on {} needs a finite value and a positive sigma",
                p.axis.name()
            ),
        ));
    }
    let errors = |pose: &Pose| polar_errors(pose, lidar, radar, noise);
    let p = levenberg_marquardt(params_of(&initial), |p| errors(&pose_of(p)));
    let alone = pose_of(&p);
    let r = errors(&alone);
    let variance_factor = r.norm_squared() / (r.len() - 6) as f64;
    let targets_sd = axis_deviations(&alone, variance_factor, errors);
    let s = variance_factor.sqrt().max(1e-9);
    let whitened = |pose: &Pose| {
        let r = errors(pose) / s;
        let held = priors.iter().map(|p| (p.axis.of(pose) - p.value) / p.sigma);
        DVector::from_iterator(r.len() + priors.len(), r.iter().copied().chain(held))
    };
    let (pose, sd) = if priors.is_empty() {
        (alone, targets_sd)
    } else {
        let p = levenberg_marquardt(params_of(&alone), |p| whitened(&pose_of(p)));
        let pose = pose_of(&p);
        (pose, axis_deviations(&pose, 1.0, whitened))
    };
    let unfixed = Axis::ALL
        .into_iter()
        .zip(targets_sd)
        .filter(|(a, sd)| {
            let bound = if a.is_rotation() {
                bounds.rotation_rad
            } else {
                bounds.translation_m
            };
            sd.is_nan() || *sd > bound
        })
        .map(|(a, _)| a)
        .collect();
    let rms = |k: usize, scale: f64| {
        (r.iter().skip(k).step_by(2).map(|v| v * v).sum::<f64>() / lidar.len() as f64).sqrt()
            * scale
    };
    Ok(BoardFit {
        residuals_m: offset_lengths(&pose, lidar, radar),
        pose,
        rms_range_m: rms(0, noise.range_m),
        rms_azimuth_rad: rms(1, noise.azimuth_rad),
        variance_factor,
        targets_sd,
        sd,
        unfixed,
    })
}

/// Each target's range and azimuth error at `pose` over their noise, two per target.
fn polar_errors(
    pose: &Pose,
    lidar: &[Point3<f64>],
    radar: &[RangeAzimuth],
    noise: MeasurementNoise,
) -> DVector<f64> {
    DVector::from_iterator(
        2 * lidar.len(),
        lidar.iter().zip(radar).flat_map(|(l, m)| {
            let p = pose * l;
            let turn = (p.y.atan2(p.x) - m.azimuth_rad + std::f64::consts::PI)
                .rem_euclid(std::f64::consts::TAU)
                - std::f64::consts::PI;
            [
                (p.coords.norm() - m.range_m) / noise.range_m,
                turn / noise.azimuth_rad,
            ]
        }),
    )
}

/// The deviations of `pose` along x, y, z and about x, y, z of the radar (the order of
/// [`Axis::ALL`]) for the residuals `f` of variance `variance`: the Jacobian of `f` over the
/// perturbation `T -> (t + v, exp(w) R)`.
fn axis_deviations(pose: &Pose, variance: f64, f: impl Fn(&Pose) -> DVector<f64>) -> [f64; 6] {
    let moved = |d: &DVector<f64>| {
        Pose::from_parts(
            Translation3::from(pose.translation.vector + Vector3::new(d[0], d[1], d[2])),
            UnitQuaternion::from_scaled_axis(Vector3::new(d[3], d[4], d[5])) * pose.rotation,
        )
    };
    let zero = DVector::zeros(6);
    let r = f(pose);
    let j = jacobian(&zero, &r, &|d| f(&moved(d)));
    let sd = deviations(&j, variance, 6);
    std::array::from_fn(|k| sd[k])
}
