//! Tests of `fusemap_pipeline::assembly::normals` (src/assembly/normals.rs).

use fusemap_pipeline::assembly::neighbours::Neighbours;
use fusemap_pipeline::assembly::normals::*;

/// Points on the plane x + y + z = 1 seen from the origin side: normals -(1,1,1)/sqrt 3
/// to round-off, curvature 0; seen from the far side they flip.
#[test]
fn plane_normals_face_the_viewpoint() {
    let pts: Vec<[f32; 3]> = (0..20)
        .flat_map(|i| {
            (0..20).map(move |j| {
                let (u, v) = (i as f32 * 0.05, j as f32 * 0.05);
                [u, v, 1.0 - u - v]
            })
        })
        .collect();
    let cloud = Neighbours::new(&pts, "plane").unwrap();
    let want = -1.0 / 3f32.sqrt();
    for n in estimate_normals(&cloud, 10, 0.0, |_| [0.0; 3]) {
        for c in n.normal {
            assert!((c - want).abs() < 1e-4, "{:?}", n.normal);
        }
        assert!(n.curvature < 1e-6);
    }
    let far = estimate_normals(&cloud, 10, 0.0, |_| [5.0; 3]);
    assert!(far.iter().all(|n| n.normal[0] > 0.5));
}

/// A plane z = 0 with one point lifted 1 cm: its offset is about 1 cm less the mean's share
/// (1/10 of it), and projecting puts it back near the plane.
#[test]
fn projection_takes_a_point_back_to_its_plane() {
    let mut pts: Vec<[f32; 3]> = (0..10)
        .flat_map(|i| (0..10).map(move |j| [i as f32 * 0.01, j as f32 * 0.01, 0.0]))
        .collect();
    pts[55][2] = 0.01;
    let cloud = Neighbours::new(&pts, "plane").unwrap();
    let n = estimate_normals(&cloud, 10, 0.0, |_| [0.0, 0.0, 1.0]);
    assert!((n[55].offset - 0.009).abs() < 5e-4, "{}", n[55].offset);
    assert!(n[55].project(pts[55])[2].abs() < 2e-3);
}

#[test]
fn too_few_neighbours_face_the_sensor() {
    let pts = [[1.0f32, 0.0, 0.0], [1.0, 0.0, 0.0]];
    let cloud = Neighbours::new(&pts, "pair").unwrap();
    let n = estimate_normals(&cloud, 10, 0.0, |_| [0.0; 3]);
    assert_eq!(n[0].normal, [-1.0, 0.0, 0.0]);
    assert_eq!(n[0].curvature, 1.0);
}
