//! Tests of `fusemap_lidar_camera::lidar_edges` (src/lidar_edges.rs).

use fusemap_lidar_camera::lidar_edges::*;
use nalgebra::Point3;

/// A box corner: the floor z = 0 and the wall x = 0 over 0 < y < 0.8.
fn floor_and_wall() -> Vec<Point3<f64>> {
    let mut pts = Vec::new();
    for i in 0..32 {
        for j in 0..32 {
            let (u, v) = (0.01 + i as f64 * 0.015, 0.1 + j as f64 * 0.02);
            pts.push(Point3::new(u, v, 0.0));
            pts.push(Point3::new(0.0, v, u));
        }
    }
    pts
}

#[test]
fn a_floor_and_a_wall_meet_on_their_edge() {
    let edges = lidar_edges(&floor_and_wall(), &EdgeSettings::outdoor(), "corner").unwrap();
    assert!(edges.len() > 20, "{}", edges.len());
    for e in &edges {
        assert!(
            e.point.x.abs() < 1e-6 && e.point.z.abs() < 1e-6,
            "{:?}",
            e.point
        );
        assert!(e.direction.y.abs() > 0.9999);
        // Only where both planes have points: y within the sampled 0.1-0.72.
        assert!(e.point.y > 0.09 && e.point.y < 0.73, "{}", e.point.y);
    }
}

#[test]
fn a_single_plane_has_no_edges_and_an_empty_cloud_no_planes() {
    let wall: Vec<Point3<f64>> = floor_and_wall()
        .into_iter()
        .filter(|p| p.z == 0.0)
        .collect();
    let e = lidar_edges(&wall, &EdgeSettings::outdoor(), "wall").unwrap_err();
    assert!(e.to_string().contains("no edge"), "{e}");
    let e = lidar_edges(&[], &EdgeSettings::outdoor(), "empty").unwrap_err();
    assert!(e.to_string().contains("no planes"), "{e}");
}
