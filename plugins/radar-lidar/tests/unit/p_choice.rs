//! Tests of `fusemap_radar_lidar::p_choice` (src/p_choice.rs).

use fusemap_radar_lidar::p_choice::*;

#[test]
fn the_break_point_of_an_exact_eq_30_curve_is_found() {
    let truth = BreakPoint {
        q: 0.934,
        alpha: 1e-5,
        beta: 2e-6,
        gamma: 0.1, // on the gamma grid
        delta: 4e-4,
    };
    let p: Vec<f64> = (0..=1000).map(|k| k as f64 / 1000.0).collect();
    let f: Vec<f64> = p.iter().map(|&x| truth.value(x)).collect();
    let b = fit_break_point(&p, &f).unwrap();
    assert!((b.q - truth.q).abs() < 0.0015, "{b:?}");
    assert!(
        p.iter()
            .all(|&x| (b.value(x) - truth.value(x)).abs() < 1e-7)
    );
}
