//! Depth-continuous edges of a LiDAR cloud (Yuan et al. 2021): within each voxel, two planes
//! whose normals are 30-150 degrees apart meet on a line; the stretch of that line where both
//! planes have points next to it is a real edge of the scene, and points are sampled along
//! it. Edges found this way are sharper than the cloud itself: each is the intersection of
//! two least-squares planes, not a row of noisy points.

use crate::voxel_planes::{Plane, PlaneSettings, voxel_planes};
use fusemap_core::{CoreError, Result};
use nalgebra::{Matrix3, Point3, Vector3};

/// How edges are extracted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EdgeSettings {
    pub planes: PlaneSettings,
    /// Plane pairs meet when their normals are this far from parallel, degrees (30 means
    /// angles 30-150).
    pub min_angle_deg: f64,
    /// A plane reaches the line when it has points within this distance of it, metres.
    pub reach_m: f64,
    /// Fewest points of each plane near the line.
    pub min_support: usize,
    /// Spacing of the samples along an edge, metres.
    pub spacing_m: f64,
}

impl EdgeSettings {
    /// Indoor defaults (0.5 m voxels).
    pub fn indoor() -> Self {
        EdgeSettings {
            planes: PlaneSettings::indoor(),
            min_angle_deg: 30.0,
            reach_m: 0.08,
            min_support: 5,
            spacing_m: 0.02,
        }
    }

    /// Outdoor defaults (1 m voxels).
    pub fn outdoor() -> Self {
        EdgeSettings {
            planes: PlaneSettings::outdoor(),
            ..Self::indoor()
        }
    }
}

/// A point on a LiDAR edge and a unit direction, whose meaning [`EdgeKind`] gives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EdgePoint {
    pub point: Point3<f64>,
    pub direction: Vector3<f64>,
    pub kind: EdgeKind,
}

/// How an edge point was found, and so what its direction is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EdgeKind {
    /// Where two planes meet: the direction runs along the edge.
    Crease,
    /// An object's outline against a further surface, found along one laser's ring
    /// ([`crate::depth_edges`]): the direction is the ring's, pointing from the object across
    /// its outline; the outline's own direction is unknown.
    Silhouette,
    /// An object's outline found between two neighbouring lasers' rings (its top or its
    /// underside): the direction is that of growing or falling elevation, across the
    /// outline, towards the further return.
    SilhouetteAcrossRings,
}

/// Samples along the plane-plane edges of `points` (named `what` in errors). Fails when the
/// cloud has no planes or its planes meet nowhere.
pub fn lidar_edges(points: &[Point3<f64>], s: &EdgeSettings, what: &str) -> Result<Vec<EdgePoint>> {
    if !(s.spacing_m > 0.0 && s.reach_m > 0.0 && s.planes.voxel_m > 0.0) {
        return Err(CoreError::invalid(
            what,
            "edge spacing, reach and voxel size must be positive",
        ));
    }
    let voxels = voxel_planes(points, &s.planes);
    if voxels.is_empty() {
        return Err(CoreError::invalid(
            what,
            format!(
                "no planes in the cloud ({} points, {} m voxels, at least {} points a plane)",
                points.len(),
                s.planes.voxel_m,
                s.planes.min_points
            ),
        ));
    }
    let cos_max = s.min_angle_deg.to_radians().cos();
    let mut edges = Vec::new();
    for v in &voxels {
        for (i, a) in v.planes.iter().enumerate() {
            for b in &v.planes[i + 1..] {
                if a.normal.dot(&b.normal).abs() > cos_max
                    || !(one_sided(a, b, s) || one_sided(b, a, s))
                {
                    continue;
                }
                // Samples outside the voxel's core belong to a neighbour.
                edges.extend(
                    edge_of(a, b, s)
                        .into_iter()
                        .filter(|e| v.core_contains(&e.point)),
                );
            }
        }
    }
    if edges.is_empty() {
        return Err(CoreError::invalid(
            what,
            format!(
                "the cloud's planes ({} voxels with planes) meet on no edge",
                voxels.len()
            ),
        ));
    }
    Ok(edges)
}

/// True when the points of `b` off plane `a` lie on one side of it (at most a tenth on the
/// other): `b` ends at `a`, as at a corner or a step. A plane through both tails of another
/// plane's range noise crosses it, and their line is no edge of the scene.
fn one_sided(a: &Plane, b: &Plane, s: &EdgeSettings) -> bool {
    let tol = s.planes.tolerance_m;
    let (mut above, mut below) = (0usize, 0usize);
    for p in &b.inliers {
        let d = a.distance(p);
        above += usize::from(d > tol);
        below += usize::from(d < -tol);
    }
    above.min(below) * 10 <= above.max(below)
}

/// Samples on the intersection line of `a` and `b` over the stretch both planes reach.
fn edge_of(a: &Plane, b: &Plane, s: &EdgeSettings) -> Vec<EdgePoint> {
    let direction = a.normal.cross(&b.normal).normalize();
    let centre = (a.inliers.iter().chain(&b.inliers))
        .fold(Vector3::zeros(), |acc, p| acc + p.coords)
        / (a.inliers.len() + b.inliers.len()) as f64;
    // The point of the line nearest the planes' common centroid:
    // a.n x = a.d, b.n x = b.d, dir x = dir c.
    let m = Matrix3::from_rows(&[
        a.normal.transpose(),
        b.normal.transpose(),
        direction.transpose(),
    ]);
    let Some(origin) = m
        .lu()
        .solve(&Vector3::new(a.offset, b.offset, direction.dot(&centre)))
    else {
        return Vec::new();
    };
    let span = |plane: &Plane| {
        let ts: Vec<f64> = plane
            .inliers
            .iter()
            .filter_map(|p| {
                let d = p.coords - origin;
                let t = d.dot(&direction);
                ((d - direction * t).norm() < s.reach_m).then_some(t)
            })
            .collect();
        (ts.len() >= s.min_support).then(|| {
            ts.iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &t| {
                    (lo.min(t), hi.max(t))
                })
        })
    };
    let (Some((lo_a, hi_a)), Some((lo_b, hi_b))) = (span(a), span(b)) else {
        return Vec::new();
    };
    let (lo, hi) = (lo_a.max(lo_b), hi_a.min(hi_b));
    if hi <= lo {
        return Vec::new();
    }
    let n = ((hi - lo) / s.spacing_m).floor() as usize + 1;
    (0..n)
        .map(|k| EdgePoint {
            point: Point3::from(origin + direction * (lo + k as f64 * s.spacing_m)),
            direction,
            kind: EdgeKind::Crease,
        })
        .collect()
}
