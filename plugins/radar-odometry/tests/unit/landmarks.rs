//! Tests of `fusemap_radar_odometry::landmarks` (src/landmarks.rs).

use fusemap_radar_odometry::landmarks::*;

#[test]
fn clusters_become_landmarks_with_their_descriptors() {
    // Three targets (a pillar, a door edge, a cabinet corner) and two stray points.
    let mut pos = Vec::new();
    let mut int = Vec::new();
    for (c, base, n) in [
        ([2.0, 1.0], 20.0, 4),
        ([5.0, -1.0], 10.0, 3),
        ([8.0, 1.0], 30.0, 5),
    ] {
        for k in 0..n {
            pos.push([c[0] + 0.05 * k as f64, c[1]]);
            int.push(base + k as f64);
        }
    }
    pos.extend([[3.5, 0.0], [6.5, 0.0]]);
    int.extend([50.0, 50.0]);
    let l = landmarks(&pos, &int, &LandmarkSettings::default()).unwrap();
    assert_eq!(l.len(), 3);
    // The first: intensities 20..23, the strongest last.
    assert_eq!(l[0].members, vec![0, 1, 2, 3]);
    assert_eq!(l[0].key, [2.15, 1.0]);
    let h = 4.0 / (1.0 / 20.0 + 1.0 / 21.0 + 1.0 / 22.0 + 1.0 / 23.0);
    assert_eq!(l[0].intensity[..2], [23.0, 21.5]);
    assert!((l[0].intensity[2] - h).abs() < 1e-12);
    assert_eq!(l[0].local, vec![-1.5, -0.5, 0.5, 1.5]);
    // GlobalSection (1 m bins): the others' keys are 3.56 m and 6.05 m away.
    let mut g = vec![0.0; 12];
    let d1 = ((5.1f64 - 2.15).powi(2) + 4.0).sqrt();
    g[d1.floor() as usize] += 1.0;
    g[6] += 1.0;
    assert_eq!(l[0].global, g);
    // A mean-intensity floor drops the weak one.
    let s = LandmarkSettings {
        min_mean_intensity: 15.0,
        ..LandmarkSettings::default()
    };
    assert_eq!(landmarks(&pos, &int, &s).unwrap().len(), 2);
}
