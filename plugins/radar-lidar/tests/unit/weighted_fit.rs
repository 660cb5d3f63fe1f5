//! Tests of `fusemap_radar_lidar::weighted_fit` (src/weighted_fit.rs).

use fusemap_core::Pose;
use fusemap_radar_lidar::association::fit_pairs;
use fusemap_radar_lidar::weighted_fit::*;
use nalgebra::{Point3, Vector3};
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

#[test]
fn weighing_the_range_noise_down_beats_kabsch() {
    // Four reflectors 1.2-1.5 m ahead; LiDAR and radar each 3 mm off along their line of
    // sight (random) and 0.3 mm across it.
    let truth = Pose::new(
        Vector3::new(0.02, -0.01, -0.2),
        Vector3::new(0.01, 0.02, -0.015),
    );
    let l = [
        Point3::new(1.54, -0.3, 0.0),
        Point3::new(1.54, 0.3, 0.0),
        Point3::new(1.24, -0.15, -0.3),
        Point3::new(1.24, 0.15, -0.3),
    ];
    let s = LineOfSightSigma {
        along_m: 0.003,
        across_m: 0.0003,
    };
    let mut rng = rand::rngs::StdRng::seed_from_u64(2);
    let along = Normal::new(0.0, s.along_m).unwrap();
    let across = Normal::new(0.0, s.across_m).unwrap();
    let mut jitter = |p: Point3<f64>| {
        let u = p.coords.normalize();
        let v = u.cross(&Vector3::z()).normalize();
        let w = u.cross(&v);
        p + u * along.sample(&mut rng) + (v * across.sample(&mut rng)) + w * across.sample(&mut rng)
    };
    let (mut kabsch, mut weighted) = (0.0, 0.0);
    for _ in 0..20 {
        let lidar: Vec<_> = l.iter().map(|p| (jitter(*p), s)).collect();
        let radar: Vec<_> = l.iter().map(|p| (jitter(truth.inverse() * p), s)).collect();
        let pairs: Vec<(usize, usize)> = (0..4).map(|i| (i, i)).collect();
        let (lp, rp): (Vec<_>, Vec<_>) = (
            lidar.iter().map(|p| p.0).collect(),
            radar.iter().map(|p| p.0).collect(),
        );
        let (k, _) = fit_pairs(&lp, &rp, &pairs).unwrap();
        let (w, rms) = fit_weighted(&lidar, &radar, &pairs).unwrap();
        assert!(rms < 3.0, "{rms}");
        kabsch += k.rotation.angle_to(&truth.rotation).powi(2);
        weighted += w.rotation.angle_to(&truth.rotation).powi(2);
    }
    assert!(weighted < 0.5 * kabsch, "{weighted} vs {kabsch}");
}
