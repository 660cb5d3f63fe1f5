//! Tests of `fusemap_radar_lidar::tps_basis` (src/tps_basis.rs).

use fusemap_radar_lidar::tps_basis::*;

#[test]
fn the_logarithm_matches_the_platforms_to_an_ulp() {
    // Geometric sweep over 600 decades plus the values near the reduction's seams.
    let mut x = 1e-300_f64;
    let mut worst = 0.0_f64;
    while x < 1e300 {
        for v in [x, x * std::f64::consts::SQRT_2, x.next_up(), x.next_down()] {
            let (ours, std) = (ln_positive(v), v.ln());
            let ulp = (std.abs().next_up() - std.abs()).max(f64::MIN_POSITIVE);
            worst = worst.max((ours - std).abs() / ulp);
        }
        x *= 1.013;
    }
    assert!(worst <= 1.0, "worst error {worst} ulp");
    assert_eq!(ln_positive(1.0), 0.0);
}

#[test]
fn the_basis_is_q_ln_q_in_2d_and_minus_r_in_3d() {
    let mut v = [0.0, 0.25, 1.0, 4.0];
    basis_of_squared::<2>(&mut v);
    let want = [0.0, 0.25 * 0.25_f64.ln(), 0.0, 4.0 * 4.0_f64.ln()];
    assert!(v.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-15));
    let mut v = [0.0, 0.25, 4.0];
    basis_of_squared::<3>(&mut v);
    assert_eq!(v, [-0.0, -0.5, -2.0]);
}
