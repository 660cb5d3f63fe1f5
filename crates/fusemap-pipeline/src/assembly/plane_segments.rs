//! Planar segmentation by region growing on normals (Rabbani et al. 2006, as PCL's
//! `RegionGrowing`): points are tried as seeds from the flattest (lowest surface variation)
//! up; a region grows through each member's `k` nearest neighbours, taking a neighbour whose
//! normal is within `max_angle_deg` of the region's plane normal and which lies within
//! `max_distance_m` of that plane. The plane is refitted (centroid and smallest principal
//! axis of the members) whenever the region has doubled. Regions smaller than `min_points`
//! are dropped and their points stay free.

use super::neighbours::Neighbours;
use super::normals::Normal;
use nalgebra::{Matrix3, Vector3};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Region-growing parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlaneSettings {
    pub neighbours: usize,
    pub max_angle_deg: f64,
    pub max_distance_m: f64,
    pub min_points: usize,
}

impl Default for PlaneSettings {
    fn default() -> Self {
        PlaneSettings {
            neighbours: 12,
            max_angle_deg: 12.0,
            max_distance_m: 0.03,
            min_points: 200,
        }
    }
}

/// A planar region: `normal . x = offset` and its points (indices into the cloud).
#[derive(Debug, Clone, PartialEq)]
pub struct PlaneRegion {
    pub normal: Vector3<f64>,
    pub offset: f64,
    pub points: Vec<usize>,
}

/// Running sums of a region's points, for its plane.
#[derive(Default)]
struct Moments {
    n: f64,
    sum: Vector3<f64>,
    outer: Matrix3<f64>,
}

impl Moments {
    fn add(&mut self, p: &Vector3<f64>) {
        self.n += 1.0;
        self.sum += p;
        self.outer += p * p.transpose();
    }

    /// The plane through the centroid along the smallest principal axis, oriented like `near`.
    fn plane(&self, near: &Vector3<f64>) -> Option<(Vector3<f64>, f64)> {
        let mean = self.sum / self.n;
        let cov = self.outer / self.n - mean * mean.transpose();
        let e = cov.symmetric_eigen();
        let mut n: Vector3<f64> = e.eigenvectors.column(e.eigenvalues.imin()).into();
        if n.dot(near) < 0.0 {
            n = -n;
        }
        n.iter().all(|v| v.is_finite()).then(|| (n, n.dot(&mean)))
    }
}

/// Gives every point of every region its region's plane normal, flipped to the side of the
/// point's own normal. A plane fitted over thousands of points is far steadier than each
/// point's PCA normal (with 2 cm range noise and 60 neighbours those scatter by several
/// degrees), and the incidence angles of the radar layer are measured against these normals.
pub fn adopt_plane_normals(regions: &[PlaneRegion], normals: &mut [[f32; 3]]) {
    for r in regions {
        let n = r.normal.map(|v| v as f32);
        for &i in &r.points {
            let own = Vector3::from(normals[i]);
            let v = if own.dot(&n) < 0.0 { -n } else { n };
            normals[i] = [v.x, v.y, v.z];
        }
    }
}

/// The planar regions of `cloud`, largest first.
pub fn segment_planes(
    cloud: &Neighbours,
    normals: &[Normal],
    s: &PlaneSettings,
) -> Vec<PlaneRegion> {
    let points = cloud.points();
    let at = |i: usize| Vector3::from(points[i].map(f64::from));
    let normal = |i: usize| Vector3::from(normals[i].normal.map(f64::from));
    let neighbours: Vec<Vec<u32>> = points
        .par_iter()
        .map(|p| {
            cloud
                .nearest(p, s.neighbours + 1)
                .iter()
                .map(|n| n.0 as u32)
                .collect()
        })
        .collect();
    let mut seeds: Vec<usize> = (0..points.len()).collect();
    seeds.sort_by(|&a, &b| normals[a].curvature.total_cmp(&normals[b].curvature));
    let cos_max = s.max_angle_deg.to_radians().cos();
    let mut owner = vec![u32::MAX; points.len()];
    let mut regions = Vec::new();
    for seed in seeds {
        if owner[seed] != u32::MAX {
            continue;
        }
        let id = regions.len() as u32;
        let (mut n, mut d) = (normal(seed), normal(seed).dot(&at(seed)));
        let mut moments = Moments::default();
        moments.add(&at(seed));
        let mut members = vec![seed];
        owner[seed] = id;
        let mut refit_at = 8;
        let mut next = 0;
        while next < members.len() {
            let i = members[next];
            next += 1;
            for &j in &neighbours[i] {
                let j = j as usize;
                if owner[j] != u32::MAX
                    || normal(j).dot(&n).abs() < cos_max
                    || (n.dot(&at(j)) - d).abs() > s.max_distance_m
                {
                    continue;
                }
                owner[j] = id;
                members.push(j);
                moments.add(&at(j));
            }
            if members.len() >= refit_at {
                if let Some((m, o)) = moments.plane(&n) {
                    (n, d) = (m, o);
                }
                refit_at *= 2;
            }
        }
        if members.len() < s.min_points {
            // Free the points again (each point is tried as a seed once, in the order above).
            for &i in &members {
                owner[i] = u32::MAX;
            }
            continue;
        }
        if let Some((m, o)) = moments.plane(&n) {
            (n, d) = (m, o);
        }
        regions.push(PlaneRegion {
            normal: n,
            offset: d,
            points: members,
        });
    }
    regions.sort_by_key(|r| std::cmp::Reverse(r.points.len()));
    regions
}
