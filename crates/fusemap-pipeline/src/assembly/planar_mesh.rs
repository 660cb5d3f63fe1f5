//! The room's triangle mesh from its planar regions: each region's points are projected into
//! the plane, thinned to one per `cell_m` square, and triangulated by a 2-D Delaunay
//! triangulation (spade); triangles with an edge longer than `max_edge_m` are dropped, so
//! holes (a doorway, the shadow behind a table) and concave outlines stay open, as an alpha
//! shape would leave them. We mesh planes rather than run greedy projection triangulation
//! over the whole cloud (seed 002's choice, PCL's `GreedyProjectionTriangulation`): a room
//! is mostly planes, a flat Delaunay mesh of each is watertight within it and its area is
//! exact, which the material area table needs; curved objects smaller than a region (the
//! cylinder) are left out of the mesh and stay in the points.

use super::plane_segments::PlaneRegion;
use fusemap_core::Mesh;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use spade::{DelaunayTriangulation, HasPosition, Point2, Triangulation};
use std::collections::HashMap;

/// Meshing parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MeshSettings {
    pub cell_m: f64,
    pub max_edge_m: f64,
}

impl Default for MeshSettings {
    fn default() -> Self {
        MeshSettings {
            cell_m: 0.03,
            max_edge_m: 0.1,
        }
    }
}

/// A vertex in a plane's coordinates, with the map point it stands for.
struct PlaneVertex {
    at: Point2<f64>,
    point: usize,
}

impl HasPosition for PlaneVertex {
    type Scalar = f64;
    fn position(&self) -> Point2<f64> {
        self.at
    }
}

/// Two unit vectors spanning the plane of normal `n`.
fn basis(n: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let helper = if n.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let u = n.cross(&helper).normalize();
    (u, n.cross(&u))
}

/// Meshes every region; a vertex takes the material of its map point (`material`). Returns
/// the mesh and, for each vertex, the map point it stands for.
pub fn planar_mesh(
    points: &[[f32; 3]],
    material: &[u16],
    regions: &[PlaneRegion],
    s: &MeshSettings,
) -> (Mesh, Vec<usize>) {
    let mut mesh = Mesh::default();
    let mut sources = Vec::new();
    for r in regions {
        let (u, v) = basis(&r.normal);
        let mut cells: HashMap<(i64, i64), usize> = HashMap::new();
        for &i in &r.points {
            let p = Vector3::from(points[i].map(f64::from));
            let key = (
                (p.dot(&u) / s.cell_m).floor() as i64,
                (p.dot(&v) / s.cell_m).floor() as i64,
            );
            cells.entry(key).or_insert(i);
        }
        let mut kept: Vec<usize> = cells.into_values().collect();
        kept.sort_unstable();
        let vertices: Vec<PlaneVertex> = kept
            .iter()
            .map(|&i| {
                let p = Vector3::from(points[i].map(f64::from));
                PlaneVertex {
                    at: Point2::new(p.dot(&u), p.dot(&v)),
                    point: i,
                }
            })
            .collect();
        let Ok(t) = DelaunayTriangulation::<PlaneVertex>::bulk_load(vertices) else {
            continue;
        };
        let mut index: HashMap<usize, u32> = HashMap::new();
        let max_sq = s.max_edge_m * s.max_edge_m;
        for face in t.inner_faces() {
            let vs = face.vertices();
            let at = vs.map(|h| h.data().at);
            let long = (0..3).any(|k| {
                let (a, b) = (at[k], at[(k + 1) % 3]);
                (a.x - b.x).powi(2) + (a.y - b.y).powi(2) > max_sq
            });
            if long {
                continue;
            }
            let tri = vs.map(|h| {
                let point = h.data().point;
                *index.entry(point).or_insert_with(|| {
                    // The vertex sits on the region's plane, under its map point.
                    let p = Vector3::from(points[point].map(f64::from));
                    let q = p - r.normal * (r.normal.dot(&p) - r.offset);
                    mesh.vertices.push([q.x as f32, q.y as f32, q.z as f32]);
                    mesh.material.push(material[point]);
                    sources.push(point);
                    (mesh.vertices.len() - 1) as u32
                })
            });
            mesh.triangles.push(tri);
        }
    }
    (mesh, sources)
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
