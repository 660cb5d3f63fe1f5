//! Tests of `fusemap_radar_odometry::trajectory_error` (src/trajectory_error.rs).

use fusemap_core::{Pose, Trajectory};
use fusemap_radar_odometry::trajectory_error::*;
use nalgebra::{Translation3, Vector3};

fn path(stamps: impl Iterator<Item = u64>, f: impl Fn(f64) -> Pose) -> Trajectory {
    let mut t = Trajectory::new();
    for s in stamps {
        t.push(s, f(s as f64 * 1e-9)).unwrap();
    }
    t
}

fn wander(t: f64) -> Pose {
    Pose::new(
        Vector3::new(t, (0.7 * t).sin(), 0.1 * t),
        Vector3::new(0.0, 0.05 * t.cos(), 0.3 * t),
    )
}

#[test]
fn association_takes_the_nearest_stamp_within_the_gap() {
    let truth = path((0..10).map(|k| k * 100_000_000), wander);
    // Estimates 4 ms late, one missing, and one 30 ms off (too far for 10 ms).
    let est = path(
        (0..10)
            .filter(|&k| k != 3)
            .map(|k| k * 100_000_000 + if k == 6 { 30_000_000 } else { 4_000_000 }),
        wander,
    );
    let a = associate(truth.samples(), est.samples(), 10_000_000, 3).unwrap();
    assert_eq!(a.reference.len(), 8);
    assert!(!a.stamps_ns.contains(&300_000_000) && !a.stamps_ns.contains(&600_000_000));
    assert!(associate(truth.samples(), est.samples(), 1_000_000, 3).is_err());
}

#[test]
fn a_moved_and_scaled_copy_aligns_to_nothing() {
    let truth = path((0..30).map(|k| k * 100_000_000), wander);
    let g = Pose::new(Vector3::new(3.0, -1.0, 0.5), Vector3::new(0.1, -0.2, 0.9));
    let scaled = path((0..30).map(|k| k * 100_000_000), |t| {
        let p = g * wander(t);
        Pose::from_parts(Translation3::from(p.translation.vector * 0.5), p.rotation)
    });
    let a = associate(truth.samples(), scaled.samples(), 0, 3).unwrap();
    let sim = ErrorStats::of(&ape(&a, Alignment::Sim3).unwrap()).unwrap();
    assert!(sim.max < 1e-9, "{sim:?}");
    let se3 = ErrorStats::of(&ape(&a, Alignment::Se3).unwrap()).unwrap();
    assert!(se3.rmse > 0.1);
    // The relative errors do not see a rigid motion, only the scale.
    let rigid = path((0..30).map(|k| k * 100_000_000), |t| g * wander(t));
    let b = associate(truth.samples(), rigid.samples(), 0, 3).unwrap();
    let (tr, rot) = rpe(&b, Alignment::None, 5).unwrap();
    assert_eq!(tr.len(), 5);
    assert!(tr.iter().chain(&rot).all(|e| *e < 1e-9));
}

#[test]
fn the_statistics_follow_numpy() {
    let s = ErrorStats::of(&[3.0, 1.0, 4.0, 1.0]).unwrap();
    assert_eq!((s.count, s.median, s.min, s.max), (4, 2.0, 1.0, 4.0));
    assert!((s.mean - 2.25).abs() < 1e-12);
    assert!((s.rmse - (27.0f64 / 4.0).sqrt()).abs() < 1e-12);
    assert!((s.std - (1.6875f64).sqrt()).abs() < 1e-12);
    assert!(ErrorStats::of(&[]).is_err());
}
