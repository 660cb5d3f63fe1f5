//! Tests of `fusemap_radar_lidar::tps` (src/tps.rs).

use fusemap_radar_lidar::affine::affine;
use fusemap_radar_lidar::cholesky;
use fusemap_radar_lidar::mapping::SpatialMapping;
use fusemap_radar_lidar::tps::*;
use fusemap_radar_lidar::tps_basis::basis_of_squared;
use nalgebra::{Vector2, Vector3};

fn warped(n: usize) -> (Vec<Vector2<f64>>, Vec<Vector2<f64>>) {
    let x: Vec<Vector2<f64>> = (0..n)
        .map(|i| {
            let t = i as f64 * 0.7;
            Vector2::new(t.sin() * 0.3 + 0.05 * i as f64, (t * 1.3).cos() * 0.2)
        })
        .collect();
    let y = x
        .iter()
        .map(|p| Vector2::new(p.x + 0.02 * (9.0 * p.y).sin(), p.y * 1.1 + 0.3))
        .collect();
    (x, y)
}

#[test]
fn p_one_interpolates_and_p_zero_is_the_affine_fit() {
    let (x, y) = warped(20);
    let s = ThinPlateSpline::fit(&x, &y, 1.0).unwrap();
    assert!(s.residuals(&x, &y).iter().all(|r| *r < 1e-9));
    let a = affine(&x, &y).unwrap();
    let z = ThinPlateSpline::fit(&x, &y, 0.0).unwrap();
    let q = Vector2::new(0.1, -0.05);
    assert!((z.map(&q) - a.map(&q)).norm() < 1e-12);
    // And the limit: a tiny p gives the affine map to 1e-6 of its scale.
    let t = ThinPlateSpline::fit(&x, &y, 1e-9).unwrap();
    assert!(
        (t.map(&q) - a.map(&q)).norm() < 1e-6,
        "{}",
        (t.map(&q) - a.map(&q)).norm()
    );
}

#[test]
fn an_affine_map_is_reproduced_exactly_at_any_p() {
    let x: Vec<Vector3<f64>> = (0..15)
        .map(|i| {
            let t = i as f64;
            Vector3::new(t.sin(), (1.7 * t).cos(), 0.1 * t)
        })
        .collect();
    let y: Vec<Vector3<f64>> = x
        .iter()
        .map(|p| Vector3::new(2.0 * p.x + p.z, p.y - 1.0, 0.5 * p.z + p.x))
        .collect();
    let s = ThinPlateSpline::fit(&x, &y, 0.7).unwrap();
    assert!(s.residuals(&x, &y).iter().all(|r| *r < 1e-9));
    let q = Vector3::new(0.3, 0.2, -0.4);
    assert!((s.map(&q) - Vector3::new(0.6 - 0.4, 0.2 - 1.0, -0.2 + 0.3)).norm() < 1e-9);
}

#[test]
fn the_shifted_cholesky_solve_equals_the_lu_of_the_bordered_system() {
    let (x, y) = warped(30);
    let (o, r) = (x.iter().sum::<Vector2<f64>>() / 30.0, 0.2);
    let x: Vec<Vector2<f64>> = x.iter().map(|a| (a - o) / r).collect();
    let mut kernel: Vec<f64> = (0..30)
        .flat_map(|j| (j + 1..30).map(move |i| (i, j)))
        .map(|(i, j)| (x[i] - x[j]).norm_squared())
        .collect();
    basis_of_squared::<2>(&mut kernel);
    for lambda in [0.0, 0.07, 3.0] {
        // Unshifted, the basis matrix is indefinite: Cholesky fails and LU solves.
        let mut square = system(&x, &y, &kernel, lambda, 0.0)
            .rows(0, 30)
            .into_owned();
        assert!(!cholesky::factor(square.as_mut_slice(), 30, 30));
        let (w0, a0) = solve_bordered(system(&x, &y, &kernel, lambda, 0.0), 3).unwrap();
        let (w1, a1) = solve_bordered(system(&x, &y, &kernel, lambda, 500.0), 3).unwrap();
        assert!(
            (w0 - w1).amax() < 1e-9 && (a0 - a1).amax() < 1e-9,
            "lambda {lambda}"
        );
    }
}

#[test]
fn repeated_points_and_collinear_sets_are_refused() {
    let (mut x, y) = warped(8);
    x[5] = x[2];
    let e = ThinPlateSpline::fit(&x, &y, 0.5).unwrap_err();
    assert!(e.to_string().contains("repeated"), "{e}");
    let line: Vec<Vector2<f64>> = (0..6).map(|i| Vector2::new(i as f64, 0.0)).collect();
    let e = ThinPlateSpline::fit(&line, &line, 0.5).unwrap_err();
    assert!(e.to_string().contains("span"), "{e}");
}
