//! Ray casting against the scene's triangles through a bounding volume hierarchy: boxes split at
//! the median centroid along their longest axis, leaves of at most four triangles, intersection
//! by the Moller-Trumbore test.

use crate::geometry::{Geometry, Triangle};
use nalgebra::{Point3, Vector3};

const LEAF: usize = 4;

#[derive(Debug, Clone, Copy)]
struct Aabb {
    lo: Point3<f64>,
    hi: Point3<f64>,
}

impl Aabb {
    fn empty() -> Self {
        Aabb {
            lo: Point3::from([f64::INFINITY; 3]),
            hi: Point3::from([f64::NEG_INFINITY; 3]),
        }
    }

    fn grow(&mut self, p: &Point3<f64>) {
        self.lo = self.lo.inf(p);
        self.hi = self.hi.sup(p);
    }

    /// Slab test; entry distance when the ray meets the box before `t_max`.
    fn hit(&self, o: &Point3<f64>, inv: &Vector3<f64>, t_max: f64) -> Option<f64> {
        let (mut t0, mut t1) = (0.0f64, t_max);
        for k in 0..3 {
            let (a, b) = ((self.lo[k] - o[k]) * inv[k], (self.hi[k] - o[k]) * inv[k]);
            let (a, b) = if a < b { (a, b) } else { (b, a) };
            t0 = t0.max(a);
            t1 = t1.min(b);
            if t0 > t1 {
                return None;
            }
        }
        Some(t0)
    }
}

#[derive(Debug, Clone, Copy)]
enum Node {
    Inner { bounds: Aabb, left: u32, right: u32 },
    Leaf { bounds: Aabb, start: u32, end: u32 },
}

impl Node {
    fn bounds(&self) -> &Aabb {
        match self {
            Node::Inner { bounds, .. } | Node::Leaf { bounds, .. } => bounds,
        }
    }
}

/// Where a ray met the scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    /// Distance along the (unit) ray direction.
    pub t: f64,
    pub point: Point3<f64>,
    /// Unit normal of the triangle, turned to face the ray's origin.
    pub normal: Vector3<f64>,
    pub material: u16,
    pub object: u32,
}

/// The scene ready for ray casting.
#[derive(Debug, Clone)]
pub struct Bvh {
    triangles: Vec<Triangle>,
    nodes: Vec<Node>,
}

impl Bvh {
    /// Builds the hierarchy over the geometry's triangles.
    pub fn new(geometry: &Geometry) -> Bvh {
        let mut tris = geometry.triangles.clone();
        let mut nodes = Vec::new();
        if !tris.is_empty() {
            let n = tris.len();
            build(&mut tris, 0, n, &mut nodes);
        }
        Bvh {
            triangles: tris,
            nodes,
        }
    }

    /// Number of triangles.
    pub fn len(&self) -> usize {
        self.triangles.len()
    }

    /// True when there is nothing to hit.
    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    /// The nearest hit of the ray `origin + t dir` (`dir` unit length) with `t` in
    /// `(1e-9, t_max)`.
    pub fn cast(&self, origin: &Point3<f64>, dir: &Vector3<f64>, t_max: f64) -> Option<Hit> {
        if self.nodes.is_empty() {
            return None;
        }
        let inv = dir.map(|d| 1.0 / d);
        let mut best: Option<(f64, usize)> = None;
        let mut stack = vec![0u32];
        while let Some(i) = stack.pop() {
            let limit = best.map_or(t_max, |b| b.0);
            let node = &self.nodes[i as usize];
            if node.bounds().hit(origin, &inv, limit).is_none() {
                continue;
            }
            match *node {
                Node::Leaf { start, end, .. } => {
                    for k in start as usize..end as usize {
                        if let Some(t) = intersect(&self.triangles[k], origin, dir)
                            && t < best.map_or(t_max, |b| b.0)
                        {
                            best = Some((t, k));
                        }
                    }
                }
                Node::Inner { left, right, .. } => {
                    stack.push(right);
                    stack.push(left);
                }
            }
        }
        best.map(|(t, k)| {
            let tri = &self.triangles[k];
            let n = tri.normal();
            Hit {
                t,
                point: origin + dir * t,
                normal: if n.dot(dir) > 0.0 { -n } else { n },
                material: tri.material,
                object: tri.object,
            }
        })
    }
}

fn build(tris: &mut [Triangle], start: usize, end: usize, nodes: &mut Vec<Node>) -> u32 {
    let mut bounds = Aabb::empty();
    let mut centroids = Aabb::empty();
    for t in &tris[start..end] {
        t.v.iter().for_each(|p| bounds.grow(p));
        centroids.grow(&Point3::from(
            (t.v[0].coords + t.v[1].coords + t.v[2].coords) / 3.0,
        ));
    }
    let index = nodes.len() as u32;
    if end - start <= LEAF {
        nodes.push(Node::Leaf {
            bounds,
            start: start as u32,
            end: end as u32,
        });
        return index;
    }
    let extent = centroids.hi - centroids.lo;
    let axis = if extent.x >= extent.y && extent.x >= extent.z {
        0
    } else if extent.y >= extent.z {
        1
    } else {
        2
    };
    let mid = (start + end) / 2;
    let key = |t: &Triangle| t.v[0][axis] + t.v[1][axis] + t.v[2][axis];
    tris[start..end].select_nth_unstable_by(mid - start, |a, b| key(a).total_cmp(&key(b)));
    nodes.push(Node::Leaf {
        bounds,
        start: 0,
        end: 0,
    });
    let left = build(tris, start, mid, nodes);
    let right = build(tris, mid, end, nodes);
    nodes[index as usize] = Node::Inner {
        bounds,
        left,
        right,
    };
    index
}

/// Moller-Trumbore ray-triangle intersection: solves `o + t d = v0 + u e1 + v e2`.
pub fn intersect(tri: &Triangle, o: &Point3<f64>, d: &Vector3<f64>) -> Option<f64> {
    let e1 = tri.v[1] - tri.v[0];
    let e2 = tri.v[2] - tri.v[0];
    let p = d.cross(&e2);
    let det = e1.dot(&p);
    if det.abs() < 1e-14 {
        return None;
    }
    let inv = 1.0 / det;
    let s = o - tri.v[0];
    let u = s.dot(&p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(&e1);
    let v = d.dot(&q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let t = e2.dot(&q) * inv;
    (t > 1e-9).then_some(t)
}
