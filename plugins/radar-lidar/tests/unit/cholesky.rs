//! Tests of `fusemap_radar_lidar::cholesky` (src/cholesky.rs).

use fusemap_radar_lidar::cholesky::*;

use nalgebra::DMatrix;

#[test]
fn the_factor_and_solves_match_nalgebra() {
    let (n, extra) = (37, 3);
    let b = DMatrix::from_fn(n, n, |i, j| ((i * 7 + j * 3) % 11) as f64 - 5.0);
    let m = &b * b.transpose() + DMatrix::identity(n, n) * n as f64;
    let c = DMatrix::from_fn(n, extra, |i, j| ((i + 2 * j) as f64).sin());
    let mut tall = m.clone().resize_vertically(n + extra, 0.0);
    tall.rows_mut(n, extra).copy_from(&c.transpose());
    assert!(factor(tall.as_mut_slice(), n + extra, n));
    let want = m.clone().cholesky().unwrap();
    for j in 0..n {
        for i in j..n {
            assert!((tall[(i, j)] - want.l()[(i, j)]).abs() < 1e-12, "{i} {j}");
        }
    }
    let forward = want.l().solve_lower_triangular(&c).unwrap();
    assert!((tall.rows(n, extra).transpose() - &forward).amax() < 1e-12);
    // And back: L^T w = L^-1 c gives w = M^-1 c.
    let mut w = forward.column(0).clone_owned();
    solve_upper(tall.as_slice(), n + extra, n, w.as_mut_slice());
    assert!((&m * w - c.column(0)).amax() < 1e-9);
}

#[test]
fn an_indefinite_matrix_is_refused() {
    let mut a = vec![1.0, 2.0, 2.0, 1.0];
    assert!(!factor(&mut a, 2, 2));
}
