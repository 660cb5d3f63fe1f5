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

#[cfg(test)]
mod tests {
    use super::*;

    fn truth() -> Pose {
        Pose::from_parts(
            Translation3::new(0.12, -0.04, 0.25),
            UnitQuaternion::from_euler_angles(0.02, -0.03, 0.06),
        )
    }

    /// 29 board poses 2-8 m out within +-60 deg (the toolbox's count), at heights `spread`
    /// about the LiDAR's plane.
    fn boards(spread: f64) -> Vec<Point3<f64>> {
        (0..29)
            .map(|i| {
                let t = i as f64;
                let (r, az) = (2.0 + 0.21 * t, (-60.0 + 4.3 * t).to_radians());
                Point3::new(r * az.cos(), r * az.sin(), spread * (1.7 * t).sin())
            })
            .collect()
    }

    /// The simulated noise, given to the fit as it is.
    const NOISE: MeasurementNoise = MeasurementNoise {
        range_m: 0.02,
        azimuth_rad: 0.5 * std::f64::consts::PI / 180.0,
    };

    fn measure(l: &[Point3<f64>], seed: u64) -> Vec<RangeAzimuth> {
        crate::range_azimuth::tests::measure(&truth(), l, [NOISE.range_m, NOISE.azimuth_rad], seed)
    }

    /// A start as a tape measure gives one: 5 cm and 2 deg off the truth. (From the identity,
    /// 25 cm and 4 deg off, two of ten draws end in the mirror basin a range-only elevation
    /// allows, 23 % worse in their noise.)
    fn start() -> Pose {
        Pose::from_parts(
            Translation3::from(truth().translation.vector + Vector3::new(0.03, -0.03, 0.03)),
            UnitQuaternion::from_euler_angles(0.02, 0.02, -0.02) * truth().rotation,
        )
    }

    /// The error of each axis of `got` against the truth, in the deviations' frame.
    fn errors(got: &Pose) -> [f64; 6] {
        let d = got.translation.vector - truth().translation.vector;
        let w = (got.rotation * truth().rotation.inverse()).scaled_axis();
        [d.x, d.y, d.z, w.x, w.y, w.z]
    }

    /// Boards spread +-1 m in height, 2 cm of range and 0.5 deg of azimuth noise: over ten
    /// noise draws every axis lands within 3.5 of its reported deviations (a 1-in-2000 miss
    /// per axis for a Gaussian), the variance factor near 1, nothing reported unfixed.
    #[test]
    fn a_spread_layout_is_recovered_within_its_deviations() {
        let l = boards(1.0);
        for seed in 0..10 {
            let m = measure(&l, seed);
            let f = board_extrinsic(&l, &m, start(), NOISE, &[], FixedBounds::default()).unwrap();
            for (k, (e, sd)) in errors(&f.pose).iter().zip(f.sd).enumerate() {
                assert!(e.abs() < 3.5 * sd, "seed {seed} axis {k}: {e} against {sd}");
            }
            assert!(
                f.sd[5] < 0.5f64.to_radians() && f.sd[0] < 0.02,
                "{:?}",
                f.sd
            );
            // The variance factor of 2 n - 6 = 52 residuals of the given noise: a chi-square
            // over its degrees of freedom, 1 +- 0.2 (one sigma), so within 0.4-1.6.
            assert!(
                (0.4..1.6).contains(&f.variance_factor),
                "{}",
                f.variance_factor
            );
            assert!(f.unfixed.is_empty(), "{:?}", f.unfixed);
        }
    }

    /// Boards within 3 cm of one height fix neither roll, pitch nor z: all three are reported
    /// unfixed (the case: roll -5.8 or +6.3 deg depending on the start), while y and
    /// yaw stay fixed. Priors of a level mount and a measured height (1 mm, 0.1 deg) hold
    /// those axes to their priors' deviations and the fit to the truth.
    #[test]
    fn a_flat_layout_is_reported_and_priors_hold_it() {
        let l = boards(0.015);
        let m = measure(&l, 3);
        let f = board_extrinsic(&l, &m, start(), NOISE, &[], FixedBounds::default()).unwrap();
        println!("flat: sd {:?}, unfixed {:?}", f.targets_sd, f.unfixed);
        for a in [Axis::Z, Axis::Roll, Axis::Pitch] {
            assert!(
                f.unfixed.contains(&a),
                "{a:?} not reported: {:?}",
                f.targets_sd
            );
        }
        // x is fixed only as well as the pitch that tilts it into z: not asserted.
        for a in [Axis::Y, Axis::Yaw] {
            assert!(
                !f.unfixed.contains(&a),
                "{a:?} reported: {:?}",
                f.targets_sd
            );
        }
        let (roll, pitch, _) = truth().rotation.euler_angles();
        let priors = [
            AxisPrior {
                axis: Axis::Z,
                value: truth().translation.z,
                sigma: 0.001,
            },
            AxisPrior {
                axis: Axis::Roll,
                value: roll,
                sigma: 0.1f64.to_radians(),
            },
            AxisPrior {
                axis: Axis::Pitch,
                value: pitch,
                sigma: 0.1f64.to_radians(),
            },
        ];
        let held =
            board_extrinsic(&l, &m, start(), NOISE, &priors, FixedBounds::default()).unwrap();
        let e = errors(&held.pose);
        for (k, (e, sd)) in e.iter().zip(held.sd).enumerate() {
            assert!(e.abs() < 3.5 * sd, "axis {k}: {e} against {sd}");
        }
        assert!(
            held.sd[2] < 0.0015 && held.sd[3] < 0.15f64.to_radians(),
            "{:?}",
            held.sd
        );
        // The priors do not hide what the targets alone fix.
        assert_eq!(held.unfixed, f.unfixed);
    }

    #[test]
    fn too_few_targets_and_bad_priors_are_refused() {
        let l = boards(0.6);
        let m = measure(&l, 1);
        let b = FixedBounds::default();
        let e = board_extrinsic(&l[..3], &m[..3], Pose::identity(), NOISE, &[], b).unwrap_err();
        assert!(e.to_string().contains("at least 4"), "{e}");
        let bad = [AxisPrior {
            axis: Axis::Z,
            value: 0.2,
            sigma: 0.0,
        }];
        let e = board_extrinsic(&l, &m, Pose::identity(), NOISE, &bad, b).unwrap_err();
        assert!(e.to_string().contains("prior on z"), "{e}");
    }
}
