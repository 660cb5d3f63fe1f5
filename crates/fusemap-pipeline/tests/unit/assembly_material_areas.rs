//! Tests of `fusemap_pipeline::assembly::material_areas` (src/assembly/material_areas.rs).

use fusemap_core::Mesh;
use fusemap_pipeline::assembly::material_areas::*;

#[test]
fn thirds_of_each_triangle() {
    let mesh = Mesh {
        vertices: vec![
            [0.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [0.0, 3.0, 0.0],
            [2.0, 3.0, 0.0],
        ],
        triangles: vec![[0, 1, 2], [1, 3, 2]],
        material: vec![1, 1, 2, 2],
    };
    let a = material_areas(&mesh);
    assert!((a[&1] - 3.0 * 2.0 / 3.0 - 3.0 / 3.0).abs() < 1e-12, "{a:?}");
    assert!((a.values().sum::<f64>() - 6.0).abs() < 1e-12);
}
