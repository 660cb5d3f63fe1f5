//! The material area table (seed 002, Table 3): the mesh's area per material, each triangle's
//! area `|(b - a) x (c - a)| / 2` shared equally among the materials of its three vertices.

use fusemap_core::Mesh;
use nalgebra::Vector3;
use std::collections::BTreeMap;

/// Square metres per material id.
pub fn material_areas(mesh: &Mesh) -> BTreeMap<u16, f64> {
    let mut areas = BTreeMap::new();
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|i| Vector3::from(mesh.vertices[i as usize].map(f64::from)));
        let third = (b - a).cross(&(c - a)).norm() / 6.0;
        for &i in t {
            *areas.entry(mesh.material[i as usize]).or_insert(0.0) += third;
        }
    }
    areas
}
