//! Tests of `fusemap_pipeline::assembly::planar_mesh` (src/assembly/planar_mesh.rs).

use fusemap_pipeline::assembly::planar_mesh::*;
use fusemap_pipeline::assembly::plane_segments::PlaneRegion;
use nalgebra::Vector3;

/// A 1 m square on a 1 cm grid with a 40 cm square hole: the mesh covers 1 - 0.16 m^2 to
/// within a cell's rim, and no triangle bridges the hole.
#[test]
fn a_square_with_a_hole() {
    let mut pts = Vec::new();
    for i in 0..=100 {
        for j in 0..=100 {
            let (x, y) = (i as f32 * 0.01, j as f32 * 0.01);
            if !(0.3..0.7).contains(&x) || !(0.3..0.7).contains(&y) {
                pts.push([x, y, 0.5]);
            }
        }
    }
    let region = PlaneRegion {
        normal: Vector3::z(),
        offset: 0.5,
        points: (0..pts.len()).collect(),
    };
    let (mesh, sources) = planar_mesh(
        &pts,
        &vec![3; pts.len()],
        &[region],
        &MeshSettings::default(),
    );
    assert_eq!(sources.len(), mesh.vertices.len());
    let area: f64 = mesh
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| Vector3::from(mesh.vertices[i as usize].map(f64::from)));
            (b - a).cross(&(c - a)).norm() / 2.0
        })
        .sum();
    assert!((area - 0.84).abs() < 0.08, "{area}");
    assert!(mesh.vertices.iter().all(|v| (v[2] - 0.5).abs() < 1e-6));
    assert!(mesh.material.iter().all(|&m| m == 3));
    for t in &mesh.triangles {
        let c = t.iter().fold([0.0f32; 2], |s, &i| {
            let v = mesh.vertices[i as usize];
            [s[0] + v[0] / 3.0, s[1] + v[1] / 3.0]
        });
        assert!(
            !((0.35..0.65).contains(&c[0]) && (0.35..0.65).contains(&c[1])),
            "{c:?}"
        );
    }
}
