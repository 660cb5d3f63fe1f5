//! Tests of `fusemap_radar_lidar::plane_projection` (src/plane_projection.rs).

use fusemap_radar_lidar::plane_projection::*;
use nalgebra::Rotation3;
use nalgebra::Vector3;

#[test]
fn points_above_a_tilted_plane_project_to_their_foot() {
    let r = Rotation3::from_euler_angles(0.4, -0.3, 0.2);
    let t = Vector3::new(0.2, 0.3, 0.9);
    let to_world = |u: f64, v: f64, h: f64| r * Vector3::new(u, v, h) + t;
    let ground: Vec<Vector3<f64>> = [(0.0, 0.0), (0.4, 0.0), (0.4, 0.6), (0.0, 0.6), (0.2, 0.3)]
        .iter()
        .map(|&(u, v)| to_world(u, v, 0.0))
        .collect();
    let f = PlaneFrame::fit(&ground).unwrap();
    assert!((f.axes.determinant() - 1.0).abs() < 1e-12);
    // The normal faces the origin (the camera).
    assert!(f.axes.column(2).dot(&f.centre) < 0.0);
    // Distances within the plane are kept, heights are dropped.
    let (a, b) = (
        f.project(&to_world(0.1, 0.1, 0.1)),
        f.project(&to_world(0.3, 0.5, 0.05)),
    );
    assert!(((a - b).norm() - (0.2f64.powi(2) + 0.4f64.powi(2)).sqrt()).abs() < 1e-12);
    assert!((f.standardise(&to_world(0.1, 0.1, 0.1)).z.abs() - 0.1).abs() < 1e-12);
}

#[test]
fn too_few_or_collinear_markers_are_refused() {
    let line: Vec<Vector3<f64>> = (0..4).map(|i| Vector3::new(i as f64, 0.0, 0.0)).collect();
    assert!(PlaneFrame::fit(&line).is_err());
    assert!(PlaneFrame::fit(&line[..2]).is_err());
}
