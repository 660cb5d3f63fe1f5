//! Tests of `fusemap_radar_lidar::procrustes` (src/procrustes.rs).

use fusemap_radar_lidar::mapping::SpatialMapping;
use fusemap_radar_lidar::procrustes::*;
use nalgebra::{Rotation3, Vector2, Vector3};

#[test]
fn exact_transforms_come_back_to_1e9() {
    let r = Rotation3::from_euler_angles(0.3, -0.2, 1.1).into_inner();
    let t = Vector3::new(0.4, -1.0, 2.5);
    let x: Vec<Vector3<f64>> = (0..12)
        .map(|i| Vector3::new((i as f64).sin(), (i as f64 * 0.7).cos(), i as f64 * 0.1))
        .collect();
    let y: Vec<Vector3<f64>> = x.iter().map(|p| r * p * 1.7 + t).collect();
    let s = similarity(&x, &y).unwrap();
    assert!((s.rotation - r).norm() < 1e-9 && (s.scale - 1.7).abs() < 1e-9);
    assert!((s.translation - t).norm() < 1e-9);
    let y: Vec<Vector3<f64>> = x.iter().map(|p| r * p + t).collect();
    let k = rigid(&x, &y).unwrap();
    assert!((k.rotation - r).norm() < 1e-9 && (k.translation - t).norm() < 1e-9);
    assert!(x.iter().zip(&y).all(|(a, b)| (k.map(a) - b).norm() < 1e-9));
}

#[test]
fn a_mirrored_set_still_gives_a_rotation() {
    let x: Vec<Vector2<f64>> = (0..6)
        .map(|i| Vector2::new(i as f64, (i * i) as f64 * 0.1))
        .collect();
    let y: Vec<Vector2<f64>> = x.iter().map(|p| Vector2::new(-p.x, p.y)).collect();
    let s = similarity(&x, &y).unwrap();
    assert!((s.rotation.determinant() - 1.0).abs() < 1e-12);
}

#[test]
fn degenerate_sets_are_refused() {
    let one = [Vector3::new(1.0, 2.0, 3.0)];
    assert!(rigid(&one, &one).is_err());
    let line: Vec<Vector3<f64>> = (0..5).map(|i| Vector3::new(i as f64, 0.0, 0.0)).collect();
    let e = rigid(&line, &line).unwrap_err();
    assert!(e.to_string().contains("collinear"), "{e}");
    let same = vec![Vector2::new(1.0, 1.0); 4];
    assert!(similarity(&same, &same).is_err());
    let nan = vec![
        Vector2::new(f64::NAN, 0.0),
        Vector2::new(1.0, 0.0),
        Vector2::new(0.0, 1.0),
    ];
    assert!(similarity(&nan, &nan).is_err());
}
