//! ICP in 3-D (the SE(3) mode): each source point, moved by the current estimate, pairs with
//! its nearest target point (a kiddo 3-D tree, queried in parallel with rayon, the queries in
//! Morton order so that neighbouring ones share cached tree nodes) within the correspondence
//! distance; a query's answer is reused while it still decides ([`crate::nearest_memory`]:
//! once the motion settles most points skip their query, and the pairs are exactly those of
//! a full search).
//! Point-to-point solves the rigid motion of the pairs in closed form (Kabsch, by
//! [`crate::umeyama`] without scale), and its iterations are Anderson-accelerated
//! ([`crate::anderson`], AA-ICP): a step that raises the truncated quadratic energy (each source
//! point's squared distance to its pair, or the correspondence distance's square) is replaced
//! by the plain one, so it settles at the plain iteration's fixed point in fewer steps (20
//! against 92 plain ones on the Open3D benchmark's room scans).
//! Point-to-plane (Chen and Medioni 1992) measures each pair along the target's normal (the
//! covariance's smallest eigenvector over its 10 nearest neighbours), `r = (T p - q) . n`, and takes the Gauss-Newton step of the linearised residuals,
//! `r + w . (T p x n) + d . n`, as the update `exp(w, d) T`: far fewer iterations on walls
//! and floors, and a smaller final error. Both stop, as Open3D's `registration_icp` does,
//! when the fitness (share of source points paired) and the pairs' RMS distance change by
//! less than their relative tolerances, or after `max_iterations`.

use crate::anderson::Anderson;
use crate::nearest_memory::{Memory, nearest_within};
use fusemap_core::{CoreError, Pose, Result};
use kiddo::{ImmutableKdTree, SquaredEuclidean};
use nalgebra::{Matrix3, Point3, Translation3, UnitQuaternion, Vector3};
use rayon::prelude::*;
use serde::Serialize;

/// What a pair's residual is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Icp3dMethod {
    PointToPoint,
    PointToPlane,
    /// Generalized ICP, plane to plane ([`crate::gicp`]).
    Gicp,
}

/// What the steps know of the surfaces besides the points.
pub enum Surface {
    Points,
    /// The target's unit normals (point-to-plane).
    Normals(Vec<Vector3<f64>>),
    /// Both clouds' regularised covariances (GICP).
    Shapes(crate::gicp::Shapes),
}

/// How the 3-D ICP iterates (Open3D's defaults, but for the distance, which has none).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Icp3dSettings {
    pub method: Icp3dMethod,
    /// Pairs farther apart are left out, metres.
    pub max_correspondence_m: f64,
    pub max_iterations: usize,
    pub relative_fitness: f64,
    pub relative_rmse: f64,
    /// Fewest pairs a step needs.
    pub min_pairs: usize,
    /// Anderson-accelerate the point-to-point iterations (`false`: plain iterations, step
    /// for step Open3D's).
    pub accelerate: bool,
}

impl Default for Icp3dSettings {
    fn default() -> Self {
        Icp3dSettings {
            method: Icp3dMethod::PointToPoint,
            max_correspondence_m: 0.1,
            max_iterations: 30,
            relative_fitness: 1e-6,
            relative_rmse: 1e-6,
            min_pairs: 10,
            accelerate: true,
        }
    }
}

/// The result: `T_target_source`, the share of source points paired and their RMS distance
/// at it, and the iterations taken.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Icp3dResult {
    pub pose: Pose,
    pub fitness: f64,
    pub rmse_m: f64,
    pub iterations: usize,
}

/// The rigid motion taking `source` onto `target`, from `initial`. Fails for too few points
/// or pairs, or non-finite coordinates.
pub fn icp_3d(
    source: &[Point3<f64>],
    target: &[Point3<f64>],
    initial: Pose,
    s: &Icp3dSettings,
) -> Result<Icp3dResult> {
    let tree = target_tree(source, target, s.min_pairs, WHAT)?;
    // Queries in space-filling-curve order: neighbouring queries walk the same tree nodes, so
    // they stay in cache (a scan's own order jumps across the room from one return to the
    // next).
    let source = &morton_order(source, s.max_correspondence_m);
    let surface = match s.method {
        Icp3dMethod::PointToPlane => Surface::Normals(target_normals(target, &tree)),
        Icp3dMethod::Gicp => Surface::Shapes(crate::gicp::Shapes::new(source, target, &tree)?),
        Icp3dMethod::PointToPoint => Surface::Points,
    };
    let max_d = s.max_correspondence_m;
    // Each source point's last nearest-neighbour answer, reused while it still decides
    // ([`crate::nearest_memory`]).
    let mut memory: Vec<Option<Memory<3>>> = vec![None; source.len()];
    let pair = |t: &Pose| -> Vec<Pair> {
        source
            .par_iter()
            .zip(memory.par_iter_mut())
            .enumerate()
            .filter_map(|(index, (p, known))| {
                let q = t * p;
                let (item, squared) =
                    nearest_within(&tree, target.len(), |i| target[i], &q, max_d, known)?;
                Some(Pair {
                    index,
                    source: *p,
                    target: item,
                    squared,
                })
            })
            .collect()
    };
    iterate(pair, source.len(), target, &surface, initial, s)
}

/// The ICP iterations from `initial`, pairing the `sources` source points with `pair` at each
/// pose: a step (Kabsch, point-to-plane with the target's normals or GICP with both clouds'
/// shapes, as `surface` holds) on the pairs, until the fitness and RMS distance settle or
/// `max_iterations`.
pub fn iterate(
    mut pair: impl FnMut(&Pose) -> Vec<Pair>,
    sources: usize,
    target: &[Point3<f64>],
    surface: &Surface,
    initial: Pose,
    s: &Icp3dSettings,
) -> Result<Icp3dResult> {
    let score = |pairs: &[Pair]| {
        let fitness = pairs.len() as f64 / sources as f64;
        let rmse =
            (pairs.iter().map(|p| p.squared).sum::<f64>() / pairs.len().max(1) as f64).sqrt();
        (fitness, rmse)
    };
    // The truncated quadratic ICP lowers: each source point's squared distance to its pair, or
    // the correspondence distance's square if it has none.
    let max_sq = s.max_correspondence_m.powi(2);
    let energy = |pairs: &[Pair]| {
        let paired: f64 = pairs.iter().map(|p| p.squared).sum();
        (paired + sources.saturating_sub(pairs.len()) as f64 * max_sq) / sources.max(1) as f64
    };
    let mut anderson = Anderson::default();
    let mut pose = initial;
    let mut pairs = pair(&pose);
    let (mut fitness, mut rmse) = score(&pairs);
    let mut iterations = 0;
    while iterations < s.max_iterations {
        if pairs.len() < s.min_pairs {
            return Err(CoreError::invalid(
                WHAT,
                format!(
                    "only {} points pair within {} m (at least {} needed)",
                    pairs.len(),
                    s.max_correspondence_m,
                    s.min_pairs
                ),
            ));
        }
        let plain = match surface {
            Surface::Points => kabsch(&pairs, target)?,
            Surface::Normals(normals) => plane_step(&pairs, target, normals, &pose)?,
            Surface::Shapes(shapes) => shapes.step(&pairs, target, &pose)?,
        };
        iterations += 1;
        // Point-to-point steps are accelerated, and an accelerated step that raises the
        // energy is replaced by the plain one.
        let fast = match s.method {
            Icp3dMethod::PointToPoint if s.accelerate => anderson.step(&pose, &plain),
            _ => plain,
        };
        let fast_pairs = pair(&fast);
        (pose, pairs) = if fast != plain && energy(&fast_pairs) > energy(&pairs) {
            anderson.reset();
            (plain, pair(&plain))
        } else {
            (fast, fast_pairs)
        };
        let (f, r) = score(&pairs);
        let settled =
            (f - fitness).abs() < s.relative_fitness && (r - rmse).abs() < s.relative_rmse;
        (fitness, rmse) = (f, r);
        if settled {
            break;
        }
    }
    Ok(Icp3dResult {
        pose,
        fitness,
        rmse_m: rmse,
        iterations,
    })
}

/// The kiddo tree of `target`, after checking that there are `min_pairs` source points and
/// a target point, all finite; `what` names the registration in errors.
pub fn target_tree(
    source: &[Point3<f64>],
    target: &[Point3<f64>],
    min_pairs: usize,
    what: &str,
) -> Result<ImmutableKdTree<f64, 3>> {
    if source.len() < min_pairs || target.is_empty() {
        return Err(CoreError::invalid(
            what,
            format!(
                "{} source and {} target points: at least {min_pairs} and 1 needed",
                source.len(),
                target.len(),
            ),
        ));
    }
    if source
        .iter()
        .chain(target)
        .any(|p| !p.iter().all(|v| v.is_finite()))
    {
        return Err(CoreError::invalid(what, "a point is not finite"));
    }
    let coords: Vec<[f64; 3]> = target.iter().map(|p| [p.x, p.y, p.z]).collect();
    ImmutableKdTree::<f64, 3>::new_from_slice(&coords)
        .map_err(|e| CoreError::invalid(what, format!("target index: {e}")))
}

/// `points` sorted along a Morton (Z-order) curve over cells of side `cell`.
fn morton_order(points: &[Point3<f64>], cell: f64) -> Vec<Point3<f64>> {
    let lo = points
        .iter()
        .fold(Vector3::repeat(f64::MAX), |a, p| a.inf(&p.coords));
    let key = |p: &Point3<f64>| {
        let c = ((p.coords - lo) / cell.max(1e-6)).map(|v| (v as u64).min((1 << 21) - 1));
        (0..21).fold(0u64, |k, b| {
            k | ((c.x >> b & 1) << (3 * b))
                | ((c.y >> b & 1) << (3 * b + 1))
                | ((c.z >> b & 1) << (3 * b + 2))
        })
    };
    let mut keyed: Vec<(u64, Point3<f64>)> = points.iter().map(|p| (key(p), *p)).collect();
    keyed.sort_unstable_by_key(|k| k.0);
    keyed.into_iter().map(|k| k.1).collect()
}

/// A source point (`index` into the source) and its partner (an index into the target).
pub struct Pair {
    /// The source point's index.
    pub index: usize,
    /// The source point, as given (before the estimate moves it).
    pub source: Point3<f64>,
    /// The partner's index in the target.
    pub target: usize,
    /// Their squared distance.
    pub squared: f64,
}

/// What errors call this registration.
const WHAT: &str = "3-D ICP";

/// The covariance of the `k` points of `points` nearest `p` (`tree` indexes `points`).
pub(crate) fn local_covariance(
    points: &[Point3<f64>],
    tree: &ImmutableKdTree<f64, 3>,
    p: &Point3<f64>,
    k: usize,
) -> Matrix3<f64> {
    let k = std::num::NonZero::new(k.min(points.len())).unwrap_or(std::num::NonZero::<usize>::MIN);
    let near = tree
        .query(&[p.x, p.y, p.z])
        .nearest_n::<SquaredEuclidean<f64>>(k)
        .execute();
    let m = near
        .iter()
        .map(|n| points[n.item as usize].coords)
        .sum::<Vector3<f64>>()
        / near.len() as f64;
    near.iter().fold(Matrix3::zeros(), |c, n| {
        let d = points[n.item as usize].coords - m;
        c + d * d.transpose()
    }) / near.len() as f64
}

/// Unit normals of `target`: the smallest principal axis of each point's 10 nearest
/// neighbours (in parallel).
fn target_normals(target: &[Point3<f64>], tree: &ImmutableKdTree<f64, 3>) -> Vec<Vector3<f64>> {
    target
        .par_iter()
        .map(|p| {
            let e = local_covariance(target, tree, p, 10).symmetric_eigen();
            let i = e.eigenvalues.imin();
            e.eigenvectors.column(i).into_owned()
        })
        .collect()
}

/// One Gauss-Newton step of the point-to-plane residuals from `pose`.
fn plane_step(
    pairs: &[Pair],
    target: &[Point3<f64>],
    normals: &[Vector3<f64>],
    pose: &Pose,
) -> Result<Pose> {
    let (h, g) = pairs
        .par_iter()
        .map(|p| {
            let q = pose * p.source;
            let n = normals[p.target];
            let r = (q - target[p.target]).dot(&n);
            let j = nalgebra::Vector6::from_iterator(
                q.coords.cross(&n).iter().chain(n.iter()).copied(),
            );
            (j * j.transpose(), j * r)
        })
        .reduce(
            || (nalgebra::Matrix6::zeros(), nalgebra::Vector6::zeros()),
            |a, b| (a.0 + b.0, a.1 + b.1),
        );
    let step = h.cholesky().map(|c| c.solve(&(-g))).ok_or_else(|| {
        CoreError::invalid(
            "3-D ICP",
            "the pairs do not fix the motion (point-to-plane)",
        )
    })?;
    let update = Pose::from_parts(
        Translation3::new(step[3], step[4], step[5]),
        UnitQuaternion::from_scaled_axis(Vector3::new(step[0], step[1], step[2])),
    );
    Ok(update * pose)
}

/// The rigid motion best taking each pair's source point onto its target point (Kabsch, as
/// [`crate::umeyama`] without scale).
fn kabsch(pairs: &[Pair], target: &[Point3<f64>]) -> Result<Pose> {
    let (x, y): (Vec<Vector3<f64>>, Vec<Vector3<f64>>) = pairs
        .iter()
        .map(|p| (p.source.coords, target[p.target].coords))
        .unzip();
    Ok(crate::umeyama::umeyama(&x, &y, false, "3-D ICP")?.0)
}
