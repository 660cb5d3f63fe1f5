//! Tests of `fusemap_radar_lidar::range_azimuth` (src/range_azimuth.rs).

use fusemap_core::Pose;
use fusemap_radar_lidar::range_azimuth::*;
use nalgebra::Point3;
use nalgebra::{Translation3, UnitQuaternion, Vector3};
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

/// Eight reflectors 1.5-4 m out, within +-40 deg, at heights -0.5..0.5 m (LiDAR frame).
fn reflectors() -> Vec<Point3<f64>> {
    (0..8)
        .map(|i| {
            let t = i as f64;
            let (r, az, z) = (
                1.5 + 0.35 * t,
                (-40.0 + 11.0 * t).to_radians(),
                0.5 * (1.3 * t).sin(),
            );
            Point3::new(r * az.cos(), r * az.sin(), z)
        })
        .collect()
}

fn truth() -> Pose {
    Pose::from_parts(
        Translation3::new(0.1, -0.05, 0.2),
        UnitQuaternion::from_euler_angles(0.035, -0.017, 0.052),
    )
}

/// Each of `l` as the radar at `pose` sees it, with `sigma` (range m, azimuth rad) of noise.
pub fn measure(pose: &Pose, l: &[Point3<f64>], sigma: [f64; 2], seed: u64) -> Vec<RangeAzimuth> {
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let (nr, na) = (
        Normal::new(0.0, sigma[0]).unwrap(),
        Normal::new(0.0, sigma[1]).unwrap(),
    );
    l.iter()
        .map(|x| {
            let p = pose * x;
            RangeAzimuth {
                range_m: p.coords.norm() + nr.sample(&mut rng),
                azimuth_rad: p.y.atan2(p.x) + na.sample(&mut rng),
            }
        })
        .collect()
}

fn start() -> Pose {
    Pose::from_parts(
        Translation3::from(truth().translation.vector + Vector3::new(0.06, 0.05, -0.06)),
        UnitQuaternion::from_euler_angles(0.03, 0.02, -0.03) * truth().rotation,
    )
}

#[test]
fn exact_measurements_give_the_extrinsic_back() {
    let l = reflectors();
    let m = measure(&truth(), &l, [0.0, 0.0], 1);
    let f = range_azimuth_extrinsic(&l, &m, start()).unwrap();
    assert!(f.pose.rotation.angle_to(&truth().rotation) < 1e-6);
    assert!((f.pose.translation.vector - truth().translation.vector).norm() < 1e-6);
    assert!(f.residuals_m.iter().all(|r| *r < 1e-8));
}

/// 2 mm of range and 0.2 deg of azimuth noise (a cascade radar's figures). A rotation about
/// the radar keeps every range, so pitch and roll show only in the azimuths of raised
/// reflectors: the yaw ends within 0.2 deg and the horizontal translation within 1 cm,
/// pitch and roll within 2 deg (1.0 deg measured here) and the whole pose within 2 cm;
/// every residual within 4 sigma of the azimuth noise at the furthest range (5.6 cm).
#[test]
fn noisy_measurements_give_it_back_within_their_noise() {
    let l = reflectors();
    let m = measure(&truth(), &l, [0.002, 0.2f64.to_radians()], 2);
    let f = range_azimuth_extrinsic(&l, &m, start()).unwrap();
    let (roll, pitch, yaw) = (f.pose.rotation * truth().rotation.inverse()).euler_angles();
    let d = f.pose.translation.vector - truth().translation.vector;
    println!(
        "roll {:.3} pitch {:.3} yaw {:.3} deg, {d:?}",
        roll.to_degrees(),
        pitch.to_degrees(),
        yaw.to_degrees()
    );
    assert!(yaw.to_degrees().abs() < 0.2, "yaw {}", yaw.to_degrees());
    assert!(roll.to_degrees().abs() < 2.0 && pitch.to_degrees().abs() < 2.0);
    assert!(d.xy().norm() < 0.01 && d.norm() < 0.02, "{d:?}");
    assert!(f.residuals_m.iter().all(|r| *r < 0.056));
}

#[test]
fn too_few_or_broken_measurements_are_refused() {
    let l = reflectors();
    let m = measure(&truth(), &l, [0.0, 0.0], 1);
    assert!(range_azimuth_extrinsic(&l[..2], &m[..2], start()).is_err());
    assert!(range_azimuth_extrinsic(&l, &m[..5], start()).is_err());
    let mut bad = m.clone();
    bad[3].range_m = f64::NAN;
    let e = range_azimuth_extrinsic(&l, &bad, start()).unwrap_err();
    assert!(e.to_string().contains("not finite"), "{e}");
}
