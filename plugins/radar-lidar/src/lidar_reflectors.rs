//! Corner reflectors in a LiDAR scan (seed 002 section 6). A metal trihedral retroreflects the
//! laser: every beam that closes the triple bounce returns the apex's range (the three mirror
//! reflections compose to a point reflection through the apex) with a reflectivity above any
//! diffuse surface's (Livox reports 151-255 for retroreflectors, 0-150 for diffuse targets).
//! Such returns are clustered, and each cluster's apex is along the centre of its lateral
//! extent at its mean range: the retroreflecting entry points are symmetric about the apex's
//! line of sight, and the range noise averages down as `1 / sqrt(n)`.
//! Where a cluster also has diffuse returns on three mutually orthogonal faces (a painted or
//! rough trihedral), the apex is instead the intersection of the three fitted planes
//! ([`fit_trihedral`]).

use crate::weighted_fit::LineOfSightSigma;
use fusemap_core::{CoreError, Result};
use fusemap_lidar_camera::voxel_planes::{PlaneSettings, planes_in};
use kiddo::{ImmutableKdTree, SquaredEuclidean};
use nalgebra::{Matrix3, Point3, Vector3};
use serde::Serialize;

/// How a reflector's apex was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ApexMethod {
    /// Intersection of three orthogonal face planes.
    Faces,
    /// Mean direction and range of the retroreflected returns.
    Retro,
}

/// A reflector found in a scan.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LidarReflector {
    /// The apex, in the scan's frame.
    pub apex: Point3<f64>,
    /// Returns the apex was taken from.
    pub points: usize,
    pub method: ApexMethod,
    /// Standard errors of the apex along the beam and across it: for retroreflected returns
    /// their range spread and their lateral spread about the mean beam, each over `sqrt(n)`;
    /// for faces the planes' RMS over `sqrt(n / 3)` both ways.
    pub sigma: LineOfSightSigma,
}

/// How reflectors are found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReflectorSettings {
    /// Returns at or above this reflectivity are retroreflected (Livox: 151).
    pub retro_intensity: f32,
    /// Retroreflected returns closer than this join one cluster, metres.
    pub cluster_gap_m: f64,
    /// Clusters with fewer returns are left out.
    pub min_points: usize,
    /// Diffuse returns this close to a cluster are tried as faces, metres.
    pub face_radius_m: f64,
    /// A face's plane tolerance, metres (about twice the range noise along the normal).
    pub face_tolerance_m: f64,
    /// A face needs this many returns.
    pub min_face_points: usize,
}

impl Default for ReflectorSettings {
    fn default() -> Self {
        ReflectorSettings {
            retro_intensity: 151.0,
            cluster_gap_m: 0.03,
            min_points: 8,
            face_radius_m: 0.1,
            face_tolerance_m: 0.03,
            min_face_points: 20,
        }
    }
}

/// The reflectors of a scan taken from the origin of its frame: `points` with their
/// reflectivities `intensity`. Strongest (most returns) first.
pub fn lidar_reflectors(
    points: &[Point3<f64>],
    intensity: &[f32],
    settings: &ReflectorSettings,
) -> Result<Vec<LidarReflector>> {
    const WHAT: &str = "lidar reflectors";
    if points.len() != intensity.len() {
        return Err(CoreError::length(WHAT, intensity.len(), points.len()));
    }
    let (retro, diffuse): (Vec<usize>, Vec<usize>) = (0..points.len())
        .filter(|&i| points[i].iter().all(|v| v.is_finite()) && intensity[i].is_finite())
        .partition(|&i| intensity[i] >= settings.retro_intensity);
    let retro: Vec<Point3<f64>> = retro.iter().map(|&i| points[i]).collect();
    let diffuse: Vec<Point3<f64>> = diffuse.iter().map(|&i| points[i]).collect();
    let diffuse_tree = tree(&diffuse);
    let mut found: Vec<LidarReflector> = clusters(&retro, settings.cluster_gap_m)
        .into_iter()
        .filter(|c| c.len() >= settings.min_points)
        .map(|c| {
            let members: Vec<Point3<f64>> = c.iter().map(|&i| retro[i]).collect();
            let by_retro = retro_apex(&members);
            let centre = by_retro.apex;
            let near: Vec<Point3<f64>> = diffuse_tree
                .as_ref()
                .map(|t| within(t, &centre, settings.face_radius_m))
                .unwrap_or_default()
                .iter()
                .map(|&i| diffuse[i])
                .collect();
            fit_trihedral(&near, settings)
                .ok()
                .filter(|f| (f.apex - centre).norm() < settings.face_radius_m)
                .unwrap_or(by_retro)
        })
        .collect();
    found.sort_by_key(|r| std::cmp::Reverse(r.points));
    Ok(found)
}

/// A kiddo tree over `points` (item = index); `None` for no points.
fn tree(points: &[Point3<f64>]) -> Option<ImmutableKdTree<f64, 3>> {
    let coords: Vec<[f64; 3]> = points.iter().map(|p| p.coords.into()).collect();
    ImmutableKdTree::new_from_slice(&coords).ok()
}

/// Indices of the points of `tree` within `radius` of `q`.
fn within(tree: &ImmutableKdTree<f64, 3>, q: &Point3<f64>, radius: f64) -> Vec<usize> {
    tree.query(&[q.x, q.y, q.z])
        .within::<SquaredEuclidean<f64>>(radius * radius)
        .execute()
        .iter()
        .map(|n| n.item as usize)
        .collect()
}

/// Single-linkage clusters of `points` with links shorter than `gap`, as index lists.
fn clusters(points: &[Point3<f64>], gap: f64) -> Vec<Vec<usize>> {
    let Some(tree) = tree(points) else {
        return Vec::new();
    };
    let mut label = vec![usize::MAX; points.len()];
    let mut out = Vec::new();
    for seed in 0..points.len() {
        if label[seed] != usize::MAX {
            continue;
        }
        let (id, mut members, mut stack) = (out.len(), Vec::new(), vec![seed]);
        label[seed] = id;
        while let Some(i) = stack.pop() {
            members.push(i);
            for j in within(&tree, &points[i], gap) {
                if label[j] == usize::MAX {
                    label[j] = id;
                    stack.push(j);
                }
            }
        }
        out.push(members);
    }
    out
}

/// The apex of retroreflected returns: the centre of their lateral extent at their mean
/// range, after dropping ranges more than three robust deviations (1.4826 MAD) from the
/// median.
fn retro_apex(points: &[Point3<f64>]) -> LidarReflector {
    let mut ranges: Vec<f64> = points.iter().map(|p| p.coords.norm()).collect();
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let mid = median(&mut ranges.clone());
    let mad = 1.4826 * median(&mut ranges.iter().map(|r| (r - mid).abs()).collect());
    let kept: Vec<&Point3<f64>> = points
        .iter()
        .filter(|p| (p.coords.norm() - mid).abs() <= 3.0 * mad.max(1e-6))
        .collect();
    ranges = kept.iter().map(|p| p.coords.norm()).collect();
    let n = ranges.len() as f64;
    let range = ranges.iter().sum::<f64>() / n;
    let spread =
        (ranges.iter().map(|r| (r - range).powi(2)).sum::<f64>() / (n - 1.0).max(1.0)).sqrt();
    let dir = kept
        .iter()
        .map(|p| p.coords.normalize())
        .sum::<Vector3<f64>>()
        .normalize();
    // The retroreflecting aperture is point-symmetric about the apex's line of sight, so the
    // midpoint of its extent along any lateral axis lies on that line: far tighter than the
    // returns' mean (error about width / n against width / sqrt(12 n)). Eight axes, and the
    // centre that best explains their midpoints.
    let (v, w) = {
        let v = dir
            .cross(&Vector3::z())
            .try_normalize(1e-9)
            .unwrap_or(Vector3::y());
        (v, dir.cross(&v))
    };
    let (mut centre, mut width) = (nalgebra::Vector2::zeros(), 0.0);
    for k in 0..8 {
        let a = std::f64::consts::PI * k as f64 / 8.0;
        let axis = v * a.cos() + w * a.sin();
        let (lo, hi) = kept.iter().fold((f64::MAX, f64::MIN), |(lo, hi), p| {
            let x = (p.coords / p.coords.norm()).dot(&axis) * range;
            (lo.min(x), hi.max(x))
        });
        centre += nalgebra::Vector2::new(a.cos(), a.sin()) * (0.5 * (lo + hi) / 4.0);
        width += (hi - lo) / 8.0;
    }
    let dir = (dir * range + v * centre.x + w * centre.y).normalize();
    LidarReflector {
        apex: Point3::from(dir * range),
        points: kept.len(),
        method: ApexMethod::Retro,
        sigma: LineOfSightSigma {
            along_m: spread / n.sqrt(),
            across_m: width / n,
        },
    }
}

/// The apex of a trihedral from returns on its faces: three planes found one after another
/// by RANSAC and refitted (`voxel_planes::planes_in`), their normals snapped to the nearest orthonormal triad (the SVD's `U V^T` of the
/// normals' matrix, as the faces are perpendicular by construction), each face's offset
/// refitted along its snapped normal, and the apex `sum_k d_k n_k`, the point on all three.
/// Fails when three faces with enough returns are not found or are not within 10 degrees of
/// perpendicular.
pub fn fit_trihedral(
    points: &[Point3<f64>],
    settings: &ReflectorSettings,
) -> Result<LidarReflector> {
    const WHAT: &str = "trihedral fit";
    let planes = planes_in(
        points.to_vec(),
        &PlaneSettings {
            tolerance_m: settings.face_tolerance_m,
            min_points: settings.min_face_points,
            min_share: 0.0,
            max_planes: 3,
            min_spread_m: 0.2 * settings.face_tolerance_m,
            ..PlaneSettings::indoor()
        },
        17,
    );
    let [a, b, c] = &planes[..] else {
        return Err(CoreError::invalid(
            WHAT,
            format!(
                "{} faces with {} or more returns found among {} points, 3 needed",
                planes.len(),
                settings.min_face_points,
                points.len()
            ),
        ));
    };
    let faces = [a, b, c];
    let normals = Matrix3::from_columns(&[a.normal, b.normal, c.normal]);
    for (a, b) in [(0, 1), (1, 2), (0, 2)] {
        if normals.column(a).dot(&normals.column(b)).abs() > 10f64.to_radians().sin() {
            return Err(CoreError::invalid(
                WHAT,
                "the three faces are not perpendicular",
            ));
        }
    }
    let svd = normals.svd(true, true);
    let (Some(u), Some(v_t)) = (svd.u, svd.v_t) else {
        return Err(CoreError::invalid(WHAT, "the face normals have no SVD"));
    };
    let triad = u * v_t;
    let mut apex = Vector3::zeros();
    let mut square = 0.0;
    // Each face's offset from its own returns alone: near the edges a face's tolerance band
    // also holds returns of its neighbours.
    let tol = settings.face_tolerance_m;
    let alone: Vec<Vec<Point3<f64>>> = (0..3)
        .map(|k| {
            faces[k]
                .inliers
                .iter()
                .filter(|p| (0..3).all(|j| j == k || faces[j].distance(p).abs() >= tol))
                .copied()
                .collect()
        })
        .collect();
    if alone.iter().any(|a| a.len() < 3) {
        return Err(CoreError::invalid(WHAT, "a face has no returns of its own"));
    }
    let count: usize = alone.iter().map(Vec::len).sum();
    for (k, inliers) in alone.iter().enumerate() {
        let n = triad.column(k).into_owned();
        let d = inliers.iter().map(|p| n.dot(&p.coords)).sum::<f64>() / inliers.len() as f64;
        square += inliers
            .iter()
            .map(|p| (n.dot(&p.coords) - d).powi(2))
            .sum::<f64>();
        apex += n * d;
    }
    Ok(LidarReflector {
        apex: Point3::from(apex),
        points: count,
        method: ApexMethod::Faces,
        sigma: {
            let s = (square / count as f64).sqrt() / (count as f64 / 3.0).sqrt();
            LineOfSightSigma {
                along_m: s,
                across_m: s,
            }
        },
    })
}
