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
