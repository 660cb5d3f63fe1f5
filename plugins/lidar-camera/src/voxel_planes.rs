//! Planes in the voxels of a LiDAR cloud, the first step of the edge extraction of Yuan et
//! al. 2021 (livox_camera_calib): the cloud is cut into cubic voxels and RANSAC takes planes
//! out of each voxel one after another, each refitted by least squares (the normal is the
//! eigenvector of the inliers' covariance with the smallest eigenvalue).

use nalgebra::{Matrix3, Point3, Vector3};
use rand::SeedableRng;
use rand::rngs::StdRng;
use rand::seq::index::sample;
use rayon::prelude::*;
use std::collections::HashMap;

/// RANSAC scores its hypotheses on at most this many of a voxel's points, drawn afresh for
/// each plane; the refits use them all. A dense scan (a Livox Mid-70 class frame of 1.6 M
/// points) puts up to 190,000 points in a 1 m voxel, and a plane's share of the voxel is known
/// from 20,000 of them within about 0.7 % (binomial standard deviation at a share of one half),
/// well inside the margin by which one plane outnumbers another. Sparser voxels are scored
/// whole.
pub const MAX_SCORED: usize = 20_000;

/// How planes are found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneSettings {
    /// Voxel side, metres (livox_camera_calib: 0.5 m indoors, 1 m outdoors).
    pub voxel_m: f64,
    /// A point is on a plane within this distance, metres (three times the range noise: the
    /// default suits a Livox Mid-70's 2 cm).
    pub tolerance_m: f64,
    /// Fewest inliers a plane needs.
    pub min_points: usize,
    /// Least share of the voxel's points a plane needs: the few points beyond the tolerance
    /// of a plane's range noise (0.3 % at three standard deviations) are no plane.
    pub min_share: f64,
    /// Most planes taken from one voxel.
    pub max_planes: usize,
    /// RANSAC hypotheses per plane.
    pub iterations: usize,
    /// Least spread (standard deviation) of a plane's points along its narrower in-plane
    /// axis, metres: narrower strips fix their normal too loosely.
    pub min_spread_m: f64,
}

impl PlaneSettings {
    /// Indoor scenes: 0.5 m voxels.
    pub fn indoor() -> Self {
        PlaneSettings {
            voxel_m: 0.5,
            tolerance_m: 0.06,
            min_points: 30,
            min_share: 0.05,
            max_planes: 4,
            iterations: 200,
            min_spread_m: 0.05,
        }
    }

    /// Outdoor scenes: 1 m voxels.
    pub fn outdoor() -> Self {
        PlaneSettings {
            voxel_m: 1.0,
            ..Self::indoor()
        }
    }
}

/// A plane `normal . x = offset` and the points that lie on it.
#[derive(Debug, Clone, PartialEq)]
pub struct Plane {
    pub normal: Vector3<f64>,
    pub offset: f64,
    pub inliers: Vec<Point3<f64>>,
}

impl Plane {
    /// Signed distance of `p` from the plane.
    pub fn distance(&self, p: &Point3<f64>) -> f64 {
        self.normal.dot(&p.coords) - self.offset
    }
}

/// One voxel's cube and its planes.
#[derive(Debug, Clone, PartialEq)]
pub struct Voxel {
    /// The corner of the cube with the smallest coordinates.
    pub min: Point3<f64>,
    pub size: f64,
    pub planes: Vec<Plane>,
}

impl Voxel {
    /// True when `p` lies in the cube's core, the central cube of half its side. The cores of
    /// the overlapping voxels tile space, so each place belongs to exactly one.
    pub fn core_contains(&self, p: &Point3<f64>) -> bool {
        let q = self.size / 4.0;
        (0..3).all(|k| p[k] >= self.min[k] + q && p[k] < self.min[k] + 3.0 * q)
    }
}

/// The planes of the voxels of `points` (voxels without planes left out). The voxels are
/// cubes of side `voxel_m` laid every half side, so that each cube overlaps its neighbours
/// by half: an edge near one cube's face lies well inside another, and a wall on a face of
/// one cube is whole in the next.
pub fn voxel_planes(points: &[Point3<f64>], s: &PlaneSettings) -> Vec<Voxel> {
    let half = s.voxel_m / 2.0;
    let mut voxels: HashMap<[i64; 3], Vec<Point3<f64>>> = HashMap::new();
    for p in points
        .iter()
        .filter(|p| p.coords.iter().all(|v| v.is_finite()))
    {
        let f = [0, 1, 2].map(|k| (p[k] / half).floor() as i64);
        for i in f[0] - 1..=f[0] {
            for j in f[1] - 1..=f[1] {
                for k in f[2] - 1..=f[2] {
                    voxels.entry([i, j, k]).or_default().push(*p);
                }
            }
        }
    }
    let mut voxels: Vec<([i64; 3], Vec<Point3<f64>>)> = voxels.into_iter().collect();
    voxels.sort_unstable_by_key(|v| v.0);
    voxels
        .into_par_iter()
        .filter_map(|(key, pts)| {
            let seed = key
                .iter()
                .fold(17u64, |h, &k| h.wrapping_mul(31) ^ k as u64);
            let planes = planes_in(pts, s, seed);
            (!planes.is_empty()).then(|| Voxel {
                min: Point3::from(key.map(|k| k as f64 * half)),
                size: s.voxel_m,
                planes,
            })
        })
        .collect()
}

/// RANSAC planes out of one voxel's points, largest first, each then refitted on the points
/// that lie on it alone: near an edge the tolerance band of one plane holds points of the
/// other, which would tilt it.
/// The random draws are seeded with `seed`, so a run repeats. `s.voxel_m` plays no part.
pub fn planes_in(all: Vec<Point3<f64>>, s: &PlaneSettings, seed: u64) -> Vec<Plane> {
    let rng = &mut StdRng::seed_from_u64(seed);
    let mut pts = all.clone();
    let mut planes = Vec::new();
    let min_points = s
        .min_points
        .max((s.min_share * all.len() as f64).ceil() as usize);
    for _ in 0..2 * s.max_planes {
        if planes.len() == s.max_planes || pts.len() < min_points.max(3) {
            break;
        }
        let drawn: Vec<Point3<f64>>;
        let scored = if pts.len() > MAX_SCORED {
            drawn = sample(rng, pts.len(), MAX_SCORED)
                .iter()
                .map(|i| pts[i])
                .collect();
            &drawn
        } else {
            &pts
        };
        let mut best: Option<(usize, Vector3<f64>, f64)> = None;
        for _ in 0..s.iterations {
            let idx = sample(rng, scored.len(), 3);
            let (a, b, c) = (
                scored[idx.index(0)],
                scored[idx.index(1)],
                scored[idx.index(2)],
            );
            let Some(n) = (b - a).cross(&(c - a)).try_normalize(1e-9) else {
                continue;
            };
            let d = n.dot(&a.coords);
            // Scored in half the tolerance: a plane cutting diagonally across a corner holds
            // many points within the full tolerance but few close to it.
            let count = scored
                .iter()
                .filter(|p| (n.dot(&p.coords) - d).abs() < 0.5 * s.tolerance_m)
                .count();
            if best.is_none_or(|b| count > b.0) {
                best = Some((count, n, d));
            }
        }
        let Some((count, n, d)) = best else { break };
        // The count in the whole voxel, as estimated from the points scored.
        let count = count * pts.len() / scored.len();
        if 2 * count < min_points {
            break;
        }
        let on: Vec<Point3<f64>> = pts
            .iter()
            .filter(|p| (n.dot(&p.coords) - d).abs() < s.tolerance_m)
            .copied()
            .collect();
        // A band that is no plane (points along a line) is set aside all the same.
        pts.retain(|p| (n.dot(&p.coords) - d).abs() >= s.tolerance_m);
        if let Some(plane) = refit(&on, s) {
            pts.retain(|p| plane.distance(p).abs() >= s.tolerance_m);
            planes.push(plane);
        }
    }
    (0..planes.len())
        .filter_map(|k| {
            let alone: Vec<Point3<f64>> = all
                .iter()
                .filter(|p| {
                    planes
                        .iter()
                        .enumerate()
                        .all(|(j, q)| (q.distance(p).abs() < s.tolerance_m) == (j == k))
                })
                .copied()
                .collect();
            if alone.len() < min_points {
                return None;
            }
            let mut plane = refit(&alone, s)?;
            plane.inliers = all
                .iter()
                .filter(|p| plane.distance(p).abs() < s.tolerance_m)
                .copied()
                .collect();
            Some(plane)
        })
        .collect()
}

/// Least-squares plane through `on` (its inliers), trimmed: refitted three times on the
/// points within 2.5 RMS of the last fit (half the tolerance at first), so that another surface crossing the tolerance band
/// does not tilt it. `None` when the points spread along a line rather than over a plane (the
/// middle eigenvalue's spread under `min_spread_m`) or scatter evenly across the tolerance
/// band (RMS distance over half the tolerance).
fn refit(on: &[Point3<f64>], s: &PlaneSettings) -> Option<Plane> {
    let (mut normal, mut offset, rms) = fit(on, s)?;
    let mut band = (2.5 * rms).min(0.5 * s.tolerance_m);
    for _ in 0..3 {
        let kept: Vec<Point3<f64>> = on
            .iter()
            .filter(|p| (normal.dot(&p.coords) - offset).abs() < band)
            .copied()
            .collect();
        if kept.len() < 3 {
            break;
        }
        let Some((n, d, r)) = fit(&kept, s) else {
            break;
        };
        (normal, offset, band) = (n, d, (2.5 * r).min(s.tolerance_m));
    }
    if rms > 0.5 * s.tolerance_m {
        return None;
    }
    Some(Plane {
        normal,
        offset,
        inliers: on
            .iter()
            .filter(|p| (normal.dot(&p.coords) - offset).abs() < s.tolerance_m)
            .copied()
            .collect(),
    })
}

/// The least-squares plane of `pts` (the normal is the covariance's eigenvector of the
/// smallest eigenvalue): normal, offset and RMS distance; `None` for a line-like spread.
fn fit(pts: &[Point3<f64>], s: &PlaneSettings) -> Option<(Vector3<f64>, f64, f64)> {
    let n = pts.len() as f64;
    let c = pts.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / n;
    let cov = pts.iter().fold(Matrix3::zeros(), |a, p| {
        let d = p.coords - c;
        a + d * d.transpose()
    }) / n;
    let eig = cov.symmetric_eigen();
    let mut order = [0, 1, 2];
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    if eig.eigenvalues[order[1]].sqrt() < s.min_spread_m {
        return None;
    }
    let normal = eig.eigenvectors.column(order[0]).into_owned();
    Some((
        normal,
        normal.dot(&c),
        eig.eigenvalues[order[0]].max(0.0).sqrt(),
    ))
}
