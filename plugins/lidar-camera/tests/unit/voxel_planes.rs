//! Tests of `fusemap_lidar_camera::voxel_planes` (src/voxel_planes.rs).

use fusemap_lidar_camera::voxel_planes::*;
use nalgebra::{Point3, Vector3};

/// Points on the two walls of a corner at x = y = 0.05 m, `n x n` on each 0.9 m square,
/// with ±1 cm of scatter off each wall.
fn corner_of(n: usize) -> Vec<Point3<f64>> {
    let mut pts = Vec::new();
    for i in 0..n {
        for j in 0..n {
            let (u, v) = (i as f64 / n as f64, j as f64 / n as f64);
            let e = 0.01 * (((i * 7 + j * 13) % 21) as f64 / 10.0 - 1.0);
            pts.push(Point3::new(0.05 + u * 0.9, 0.05 + e, 0.05 + v * 0.9));
            pts.push(Point3::new(0.05 + e, 0.05 + u * 0.9, 0.05 + v * 0.9));
        }
    }
    pts
}

fn corner() -> Vec<Point3<f64>> {
    corner_of(40)
}

/// A voxel denser than `MAX_SCORED` (2 x 40,000 points) is scored on a sample and still
/// gives both walls, each refitted on all its points.
#[test]
fn a_dense_voxel_is_scored_on_a_sample() {
    let pts = corner_of(200);
    assert!(pts.len() > 3 * MAX_SCORED);
    let planes = planes_in(pts, &PlaneSettings::outdoor(), 7);
    assert_eq!(planes.len(), 2);
    for q in &planes {
        let axis = q.normal.x.abs().max(q.normal.y.abs());
        assert!(axis > 0.999, "{:?}", q.normal);
        assert!((q.offset.abs() - 0.05).abs() < 0.002, "{}", q.offset);
        assert!(q.inliers.len() >= 38_000, "{}", q.inliers.len());
    }
}

#[test]
fn a_corner_gives_its_two_walls() {
    let s = PlaneSettings::outdoor();
    let voxels = voxel_planes(&corner(), &s);
    // The voxel whose cube holds the whole corner (cubes of 1 m every 0.5 m).
    let v = voxels
        .iter()
        .find(|v| v.min == Point3::origin())
        .expect("the voxel at the origin");
    let p = &v.planes;
    assert_eq!(p.len(), 2);
    let mut normals: Vec<Vector3<f64>> = p.iter().map(|q| q.normal).collect();
    normals.sort_by(|a, b| a.y.abs().total_cmp(&b.y.abs()));
    assert!(normals[0].x.abs() > 0.999 && normals[1].y.abs() > 0.999);
    for q in p {
        assert!((q.offset.abs() - 0.05).abs() < 0.002, "{}", q.offset);
        assert!(q.inliers.len() >= 1500);
    }
}

#[test]
fn points_along_a_line_are_no_plane() {
    let line: Vec<Point3<f64>> = (0..200)
        .map(|i| Point3::new(i as f64 * 0.004, 0.001 * (i % 3) as f64, 0.0))
        .collect();
    assert!(voxel_planes(&line, &PlaneSettings::outdoor()).is_empty());
}
