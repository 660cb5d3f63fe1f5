//! Tests of `fusemap_radar_lidar::affine` (src/affine.rs).

use fusemap_radar_lidar::affine::*;
use fusemap_radar_lidar::mapping::SpatialMapping;
use nalgebra::{Matrix2, Vector2};

#[test]
fn an_exact_affine_map_comes_back_to_1e9() {
    let m = Matrix2::new(1.2, 0.3, -0.1, 0.8);
    let t = Vector2::new(0.5, -0.2);
    let x: Vec<Vector2<f64>> = (0..9)
        .map(|i| Vector2::new((i % 3) as f64, (i / 3) as f64 + 0.1 * i as f64))
        .collect();
    let y: Vec<Vector2<f64>> = x.iter().map(|p| m * p + t).collect();
    let a = affine(&x, &y).unwrap();
    assert!((a.matrix - m).norm() < 1e-9 && (a.translation - t).norm() < 1e-9);
    assert!((a.map(&x[4]) - y[4]).norm() < 1e-9);
}

#[test]
fn collinear_points_and_too_few_are_refused() {
    let line: Vec<Vector2<f64>> = (0..5)
        .map(|i| Vector2::new(i as f64, 2.0 * i as f64))
        .collect();
    let e = affine(&line, &line).unwrap_err();
    assert!(e.to_string().contains("span"), "{e}");
    assert!(affine(&line[..2], &line[..2]).is_err());
}
