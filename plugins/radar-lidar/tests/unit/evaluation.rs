//! Tests of `fusemap_radar_lidar::evaluation` (src/evaluation.rs).

use fusemap_radar_lidar::evaluation::*;

#[test]
fn divisions_are_disjoint_cover_everything_and_repeat() {
    let s = Splits::default();
    let (a, b) = s.division(106, 7);
    assert_eq!((a.len(), b.len()), (74, 32));
    let mut all: Vec<usize> = a.iter().chain(&b).copied().collect();
    all.sort();
    assert_eq!(all, (0..106).collect::<Vec<_>>());
    assert_eq!(s.division(106, 7), (a, b));
    assert_ne!(s.division(106, 8).0, s.division(106, 7).0);
}

#[test]
fn medians_and_means() {
    let s = summary(&[3.0, 1.0, 2.0, 10.0]);
    assert_eq!((s.median, s.mean), (2.5, 4.0));
    assert!((rms(&[3.0, 4.0]) - 12.5f64.sqrt()).abs() < 1e-12);
}
