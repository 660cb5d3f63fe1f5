//! Tests of `fusemap_pipeline::assembly::voxel_filter` (src/assembly/voxel_filter.rs).

use fusemap_pipeline::assembly::voxel_filter::*;

/// Two points in one 1 m voxel average to their midpoint; a point in the next voxel stays
/// alone; the input order does not matter.
#[test]
fn centroids_per_voxel() {
    let pts = [[0.1, 0.1, 0.1], [2.5, 0.2, 0.3], [0.5, 0.3, 0.9]];
    let v = voxel_filter(&pts, 1.0, "test").unwrap();
    assert_eq!(v.centroids.len(), 2);
    let first = v.centroids[0];
    assert!((first[0] - 0.3).abs() < 1e-6 && (first[2] - 0.5).abs() < 1e-6);
    assert_eq!(v.centroids[1], [2.5, 0.2, 0.3]);
    assert_eq!(v.representative, vec![0, 1]);
    let reversed: Vec<_> = pts.iter().rev().copied().collect();
    assert_eq!(
        voxel_filter(&reversed, 1.0, "test").unwrap().centroids,
        v.centroids
    );
}

/// A dense line of points 1 mm apart over 1 m leaves one point a 1 cm voxel.
#[test]
fn one_point_per_occupied_voxel() {
    let pts: Vec<[f32; 3]> = (0..1000).map(|i| [i as f32 * 0.001, 0.0, 0.0]).collect();
    let v = voxel_filter(&pts, 0.01, "line").unwrap();
    assert!(
        (99..=101).contains(&v.centroids.len()),
        "{}",
        v.centroids.len()
    );
}

#[test]
fn bad_input_is_named() {
    assert!(
        voxel_filter(&[], 0.1, "empty")
            .unwrap()
            .centroids
            .is_empty()
    );
    let e = voxel_filter(&[[0.0, f32::NAN, 0.0]], 0.1, "scan 3").unwrap_err();
    assert!(
        e.to_string().contains("scan 3") && e.to_string().contains("point 0"),
        "{e}"
    );
    assert!(voxel_filter(&[[0.0; 3]], 0.0, "x").is_err());
    let e = voxel_filter(&[[0.0; 3], [1e6, 0.0, 0.0]], 1e-4, "wide").unwrap_err();
    assert!(e.to_string().contains("larger voxel"), "{e}");
}
