//! Tests of `fusemap_radar_lidar::board_extrinsic` (src/board_extrinsic.rs).

use fusemap_core::Pose;
use fusemap_radar_lidar::board_extrinsic::*;
use fusemap_radar_lidar::range_azimuth::RangeAzimuth;
use nalgebra::{Point3, Translation3, UnitQuaternion, Vector3};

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
    crate::range_azimuth::measure(&truth(), l, [NOISE.range_m, NOISE.azimuth_rad], seed)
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
    let held = board_extrinsic(&l, &m, start(), NOISE, &priors, FixedBounds::default()).unwrap();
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
