//! Tests of `fusemap_radar_odometry::landmark_match` (src/landmark_match.rs).

use fusemap_radar_odometry::landmark_match::*;
use fusemap_radar_odometry::landmarks::Landmark;

#[test]
fn wasserstein_of_shifted_and_uneven_samples() {
    // A shift by 5 costs 5.
    assert!((wasserstein_1(&[0.0, 1.0, 3.0], &[5.0, 6.0, 8.0]) - 5.0).abs() < 1e-12);
    // Quantiles 0 | 1 at 1/2 against 0 | 1 at 2/3: they differ by 1 over 1/6.
    assert!((wasserstein_1(&[0.0, 1.0], &[0.0, 0.0, 1.0]) - 1.0 / 6.0).abs() < 1e-12);
    assert_eq!(wasserstein_1(&[], &[1.0]), f64::INFINITY);
}

#[test]
fn pearson_of_related_and_constant_samples() {
    assert!((pearson(&[1.0, 2.0, 3.0], &[2.0, 4.0, 6.0]) - 1.0).abs() < 1e-12);
    assert!((pearson(&[1.0, 2.0, 3.0], &[3.0, 2.0, 1.0]) + 1.0).abs() < 1e-12);
    assert_eq!(pearson(&[1.0, 1.0], &[0.0, 2.0]), 0.0);
}

fn landmark(key: [f64; 2], local: Vec<f64>) -> Landmark<2> {
    Landmark {
        members: vec![0],
        key,
        intensity: [0.0; 3],
        local,
        global: vec![1.0, 0.0, 2.0],
    }
}

#[test]
fn the_prior_and_the_descriptors_pick_the_match() {
    // The radar moved 0.4 m forward: previous keys are current keys + 0.4 in x.
    let previous = vec![
        landmark([2.42, 1.0], vec![-1.0, 1.0]),
        // Where the prior puts the first landmark, but of another intensity shape.
        landmark([2.4, 1.0], vec![-20.0, 20.0]),
        landmark([6.4, -1.0], vec![-2.0, 2.0]),
    ];
    let current = vec![
        landmark([2.0, 1.0], vec![-1.2, 1.2]),
        landmark([6.0, -1.0], vec![-2.0, 2.0]),
        landmark([9.0, 0.0], vec![0.0]), // new: nothing within the gate
    ];
    let carry = |k: &[f64; 2]| [k[0] + 0.4, k[1]];
    let m = match_landmarks(&current, &previous, carry, &MatchSettings::default());
    assert_eq!(m, vec![(0, 0), (1, 2)]);
    // Without the prior the 0.4 m motion is still inside the 0.5 m gate; not 0.1 m.
    let m = match_landmarks(&current, &previous, |k| *k, &MatchSettings::default());
    assert_eq!(m, vec![(0, 0), (1, 2)]);
    let tight = MatchSettings {
        gate_m: 0.1,
        ..MatchSettings::default()
    };
    assert!(match_landmarks(&current, &previous, |k| *k, &tight).is_empty());
}
