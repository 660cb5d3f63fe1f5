//! Depth-discontinuous edges of a spinning LiDAR's scan: where the range jumps between two
//! neighbouring returns of one laser, the nearer return lies on an object's silhouette
//! (Levinson and Thrun 2013 score a camera-LiDAR extrinsic on such range jumps). Each laser's
//! returns form one ring, in azimuth order. The edge point is the near return, with its ring's
//! direction pointing across the outline towards the far return. Where exactly the outline
//! lies relative to the near return depends on the beam's width and the detector (a beam
//! half on the object may still return from it, so objects look wider than they are), and
//! is left to the refinement to estimate ([`crate::edge_refine`]'s outline offset). The
//! outline's own direction is unknown (a HDL-64E's rings lie 0.4 deg apart, 5 px of a KITTI
//! camera), so the point carries only the ring's direction, which the outline crosses.
//!
//! A plane-plane edge ([`crate::lidar_edges`]) needs two planes in one voxel; in a single
//! street scan most objects (posts, bicycles, people, bushes, building corners against the
//! sky) show no second plane but a clear silhouette.

use crate::lidar_edges::{EdgeKind, EdgePoint};
use fusemap_core::{AttributeColumn, CoreError, Result};
use kiddo::{ImmutableKdTree, SquaredEuclidean};
use nalgebra::{Point3, Vector3};
use std::num::NonZero;

/// When a range jump is a silhouette.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DepthEdgeSettings {
    /// The far return lies at least this much further, metres ...
    pub min_jump_m: f64,
    /// ... and at least this fraction of the near range further.
    pub min_jump_relative: f64,
    /// The near return's other neighbour lies within this fraction of its range: a return
    /// alone between two surfaces (a mixed return, half on each) is no silhouette.
    pub continuity_relative: f64,
    /// Neighbouring returns are at most this many median azimuth steps apart (a wider gap is
    /// a dropout: no return, so nothing is known of what lies beyond).
    pub max_gap_steps: f64,
    /// A silhouette point needs two others within this fraction of its range (at least
    /// 0.15 m).
    pub neighbourhood_relative: f64,
    /// Nearest ranges closer than this are the vehicle itself, metres.
    pub min_range_m: f64,
}

impl Default for DepthEdgeSettings {
    fn default() -> Self {
        DepthEdgeSettings {
            min_jump_m: 0.5,
            min_jump_relative: 0.1,
            continuity_relative: 0.03,
            max_gap_steps: 2.5,
            neighbourhood_relative: 0.06,
            min_range_m: 2.5,
        }
    }
}

/// Each laser's returns, in azimuth order: from a `ring` column when the cloud has one (a
/// ROS driver's PCD or PLY), else from the order of the points, as a spinning LiDAR writes
/// them laser after laser (KITTI's `.bin` scans): a new ring begins where the azimuth wraps
/// round. Fails, naming `what`, when neither gives at least 4 rings of 50 returns.
pub fn scan_rings(
    points: &[Point3<f64>],
    ring: Option<&AttributeColumn>,
    what: &str,
) -> Result<Vec<Vec<usize>>> {
    let azimuth_of = |i: usize| azimuth(&points[i]);
    let rings: Vec<Vec<usize>> = match ring {
        Some(column) => {
            let mut by_ring = std::collections::BTreeMap::<i64, Vec<usize>>::new();
            for i in 0..points.len() {
                let id = column.get_f64(i).filter(|v| v.is_finite()).ok_or_else(|| {
                    CoreError::invalid(what, format!("point {i} has no ring number"))
                })?;
                by_ring.entry(id as i64).or_default().push(i);
            }
            by_ring
                .into_values()
                .map(|mut r| {
                    r.sort_by(|&a, &b| azimuth_of(a).total_cmp(&azimuth_of(b)));
                    r
                })
                .collect()
        }
        None => {
            // The spin's sense: the sign of the typical step between consecutive returns.
            let sense = (1..points.len())
                .map(|i| wrap(azimuth_of(i) - azimuth_of(i - 1)).signum())
                .sum::<f64>()
                .signum();
            let mut rings = vec![Vec::new()];
            for i in 0..points.len() {
                if i > 0 && sense * (azimuth_of(i) - azimuth_of(i - 1)) < -std::f64::consts::PI {
                    rings.push(Vec::new());
                }
                if let Some(r) = rings.last_mut() {
                    r.push(i);
                }
            }
            rings
        }
    };
    let full = rings.iter().filter(|r| r.len() >= 50).count();
    if full < 4 {
        return Err(CoreError::invalid(
            what,
            format!(
                "the scan's returns form {full} laser rings of 50 or more (at least 4 needed): \
                 not a spinning LiDAR's scan in laser order, and no ring column"
            ),
        ));
    }
    Ok(rings)
}

/// `a` in (-pi, pi].
pub fn wrap(a: f64) -> f64 {
    let t = std::f64::consts::TAU;
    a - t * ((a + std::f64::consts::PI) / t).ceil() + t
}

/// The azimuth of `p` about the LiDAR's spin axis (z).
fn azimuth(p: &Point3<f64>) -> f64 {
    p.y.atan2(p.x)
}

/// The median of `v` (the upper one of an even count); `None` when empty.
fn median(mut v: Vec<f64>) -> Option<f64> {
    let mid = v.len() / 2;
    (!v.is_empty()).then(|| *v.select_nth_unstable_by(mid, f64::total_cmp).1)
}

/// The absolute azimuth steps between consecutive returns of `ring`.
fn azimuth_steps<'a>(
    points: &'a [Point3<f64>],
    ring: &'a [usize],
) -> impl Iterator<Item = f64> + 'a {
    ring.windows(2)
        .map(|w| wrap(azimuth(&points[w[1]]) - azimuth(&points[w[0]])).abs())
}

/// The silhouette edges of a scan whose laser rings are `rings` (from [`scan_rings`]): those
/// along each ring and those between neighbouring rings; a silhouette point with fewer than
/// two others within its neighbourhood (a lone return of a leaf, a spurious jump) is left
/// out.
pub fn depth_edges(
    points: &[Point3<f64>],
    rings: &[Vec<usize>],
    s: &DepthEdgeSettings,
) -> Vec<EdgePoint> {
    let mut silhouette: Vec<EdgePoint> = rings
        .iter()
        .flat_map(|r| ring_silhouette(points, r, s))
        .collect();
    silhouette.extend(between_rings(points, rings, s));
    let coords: Vec<[f64; 3]> = silhouette
        .iter()
        .map(|e| [e.point.x, e.point.y, e.point.z])
        .collect();
    let Ok(tree) = ImmutableKdTree::<f64, 3>::new_from_slice(&coords) else {
        return Vec::new();
    };
    let three = NonZero::new(3).unwrap_or(NonZero::<usize>::MIN);
    silhouette
        .iter()
        .filter(|e| {
            let p = &e.point;
            let radius = (s.neighbourhood_relative * p.coords.norm()).max(0.15);
            tree.query(&[p.x, p.y, p.z])
                .nearest_n::<SquaredEuclidean<f64>>(three)
                .within(radius * radius)
                .execute()
                .len()
                == 3
        })
        .copied()
        .collect()
}

/// Whether `far` lies beyond `near` by a silhouette's jump.
fn jumps(near: &Point3<f64>, far: &Point3<f64>, s: &DepthEdgeSettings) -> bool {
    let r = near.coords.norm();
    r >= s.min_range_m && far.coords.norm() - r >= s.min_jump_m.max(s.min_jump_relative * r)
}

/// Whether `other` continues the surface of `p` (its range within `continuity_relative`).
fn continues(p: &Point3<f64>, other: &Point3<f64>, s: &DepthEdgeSettings) -> bool {
    (other.coords.norm() - p.coords.norm()).abs() <= s.continuity_relative * p.coords.norm()
}

/// The silhouette points of one ring: each near return beside a far one, with the ring's
/// direction from it towards the far one.
fn ring_silhouette(
    points: &[Point3<f64>],
    ring: &[usize],
    s: &DepthEdgeSettings,
) -> Vec<EdgePoint> {
    let Some(step) = median(azimuth_steps(points, ring).collect()) else {
        return Vec::new();
    };
    let near = |a: &Point3<f64>, b: &Point3<f64>| {
        wrap(azimuth(b) - azimuth(a)).abs() <= s.max_gap_steps * step
    };
    let mut out = Vec::new();
    for k in 1..ring.len().saturating_sub(1) {
        let p = &points[ring[k]];
        // Against each neighbour in turn, with the return on the other side as the object's
        // continuation.
        for (beyond, behind) in [(ring[k + 1], ring[k - 1]), (ring[k - 1], ring[k + 1])] {
            let (q, o) = (&points[beyond], &points[behind]);
            if near(p, q) && near(o, p) && continues(p, o, s) && jumps(p, q, s) {
                let outward = Vector3::new(-p.y, p.x, 0.0) * wrap(azimuth(q) - azimuth(p)).signum();
                if let Some(direction) = outward.try_normalize(1e-9) {
                    out.push(EdgePoint {
                        point: *p,
                        direction,
                        kind: EdgeKind::Silhouette,
                    });
                }
            }
        }
    }
    out
}

/// The silhouette points between rings neighbouring in elevation: a return whose nearest
/// return in azimuth on the next ring up or down lies beyond it (the top or the underside of
/// an object), put half-way in elevation towards that return (the outline lies somewhere in
/// the gap between the two lasers, several beam widths wide), with the direction of growing
/// elevation towards it. The near return must continue along its own ring.
fn between_rings(
    points: &[Point3<f64>],
    rings: &[Vec<usize>],
    s: &DepthEdgeSettings,
) -> Vec<EdgePoint> {
    let azimuth_of = |i: usize| azimuth(&points[i]);
    let elevation = |i: usize| points[i].z.atan2(points[i].coords.xy().norm());
    // Rings in elevation order, each with its returns sorted by azimuth (and their place in
    // the ring, for the continuity test).
    let mut by_elevation: Vec<(f64, &Vec<usize>)> = rings
        .iter()
        .filter(|r| r.len() >= 3)
        .filter_map(|r| Some((median(r.iter().map(|&i| elevation(i)).collect())?, r)))
        .collect();
    by_elevation.sort_by(|a, b| a.0.total_cmp(&b.0));
    let gaps: Vec<f64> = by_elevation.windows(2).map(|w| w[1].0 - w[0].0).collect();
    let (Some(gap), Some(step)) = (
        median(gaps),
        median(
            rings
                .iter()
                .flat_map(|r| azimuth_steps(points, r))
                .collect(),
        ),
    ) else {
        return Vec::new();
    };
    let sorted: Vec<Vec<(f64, usize)>> = by_elevation
        .iter()
        .map(|(_, r)| {
            let mut v: Vec<(f64, usize)> = (0..r.len()).map(|k| (azimuth_of(r[k]), k)).collect();
            v.sort_by(|a, b| a.0.total_cmp(&b.0));
            v
        })
        .collect();
    let continues_along = |ring: &[usize], k: usize| {
        let p = &points[ring[k]];
        [k.wrapping_sub(1), k + 1]
            .iter()
            .filter_map(|&j| ring.get(j))
            .any(|&j| continues(p, &points[j], s))
    };
    let mut out = Vec::new();
    for w in 0..by_elevation.len().saturating_sub(1) {
        if by_elevation[w + 1].0 - by_elevation[w].0 > 3.0 * gap {
            continue;
        }
        for (from, to) in [(w, w + 1), (w + 1, w)] {
            let (ring, other) = (by_elevation[from].1, by_elevation[to].1);
            for (k, &i) in ring.iter().enumerate() {
                let a = azimuth_of(i);
                let at = sorted[to].partition_point(|(b, _)| *b < a);
                let nearest = [at.wrapping_sub(1), at, 0, sorted[to].len() - 1]
                    .iter()
                    .filter_map(|&j| sorted[to].get(j))
                    .min_by(|x, y| wrap(x.0 - a).abs().total_cmp(&wrap(y.0 - a).abs()));
                let Some(&(b, j)) = nearest else {
                    continue;
                };
                let (p, q) = (&points[i], &points[other[j]]);
                if wrap(b - a).abs() > s.max_gap_steps * step
                    || !jumps(p, q, s)
                    || !continues_along(ring, k)
                {
                    continue;
                }
                let bisector = (p.coords.normalize() + q.coords.normalize()).normalize();
                let up = Vector3::new(-p.x * p.z, -p.y * p.z, p.coords.xy().norm_squared());
                let towards = if by_elevation[to].0 > by_elevation[from].0 {
                    1.0
                } else {
                    -1.0
                };
                if let Some(direction) = (up * towards).try_normalize(1e-12) {
                    out.push(EdgePoint {
                        point: Point3::from(bisector * p.coords.norm()),
                        direction,
                        kind: EdgeKind::SilhouetteAcrossRings,
                    });
                }
            }
        }
    }
    out
}
