//! Planar ICP between radar scans, in two forms. Point-to-point ([`icp`]): the source points
//! are moved by the current estimate, each takes its nearest target point (a kiddo 2-D tree)
//! when within the pair distance, and the rigid motion of the pairs is solved in closed form
//! (the 2-D Kabsch step: the angle of the pairs' centred cross-covariance). With a prior
//! ([`icp_with_prior`]): a pair's residual is the distance between its points, or the
//! distance along the normal of the target's local line (the principal axes of its nearest
//! neighbours), and a prior pose enters as three weighted residuals, so
//! motion along a corridor's walls, which the walls cannot fix, comes from the prior (the
//! Doppler) while the walls fix the sideways motion and the heading; Gauss-Newton on
//! `(tx, ty, theta)`. Both repeat until the motion stops changing, the pair distance shrinking
//! from `max_pair_m` to a third of it. Each point's nearest target point is reused while it
//! still decides ([`crate::nearest_memory`]), exactly as a full search would answer.

use crate::nearest_memory::{Memory, nearest_within};
use fusemap_core::{CoreError, Result};
use kiddo::{ImmutableKdTree, SquaredEuclidean};
use nalgebra::{Isometry2, Point2, Vector2};

/// How ICP iterates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IcpSettings {
    pub max_pair_m: f64,
    pub iterations: usize,
    /// Fewest pairs a step needs.
    pub min_pairs: usize,
}

impl Default for IcpSettings {
    fn default() -> Self {
        IcpSettings {
            max_pair_m: 0.6,
            iterations: 100,
            min_pairs: 6,
        }
    }
}

/// The kiddo tree of `target`, after checking there are at least `min_target` target and
/// `min_pairs` source points.
fn target_tree(
    source: &[Point2<f64>],
    target: &[Point2<f64>],
    min_target: usize,
    s: &IcpSettings,
) -> Result<ImmutableKdTree<f64, 2>> {
    if target.len() < min_target || source.len() < s.min_pairs {
        return Err(CoreError::invalid(
            "ICP",
            format!(
                "{} source and {} target points: at least {} and {min_target} needed",
                source.len(),
                target.len(),
                s.min_pairs
            ),
        ));
    }
    let pts: Vec<[f64; 2]> = target.iter().map(|p| [p.x, p.y]).collect();
    ImmutableKdTree::<f64, 2>::new_from_slice(&pts)
        .map_err(|e| CoreError::invalid("ICP", format!("target index: {e}")))
}

/// The motion taking `source` onto `target`, from `initial`. Fails when fewer than
/// `min_pairs` points pair up.
pub fn icp(
    source: &[Point2<f64>],
    target: &[Point2<f64>],
    initial: Isometry2<f64>,
    s: &IcpSettings,
) -> Result<Isometry2<f64>> {
    let tree = target_tree(source, target, 1, s)?;
    let mut t = initial;
    let mut memory: Vec<Option<Memory<2>>> = vec![None; source.len()];
    for it in 0..s.iterations {
        let frac = it as f64 / (s.iterations.max(2) - 1) as f64;
        let max_d = s.max_pair_m * (1.0 - frac * 2.0 / 3.0);
        let pairs: Vec<(Point2<f64>, Point2<f64>)> = source
            .iter()
            .zip(&mut memory)
            .filter_map(|(p, known)| {
                let (i, _) =
                    nearest_within(&tree, target.len(), |i| target[i], &(t * p), max_d, known)?;
                Some((*p, target[i]))
            })
            .collect();
        if pairs.len() < s.min_pairs {
            return Err(CoreError::invalid(
                "ICP",
                format!(
                    "only {} points pair within {max_d:.2} m (at least {} needed)",
                    pairs.len(),
                    s.min_pairs
                ),
            ));
        }
        let n = pairs.len() as f64;
        let (ms, mt) = pairs
            .iter()
            .fold((Vector2::zeros(), Vector2::zeros()), |(a, b), (p, q)| {
                (a + p.coords / n, b + q.coords / n)
            });
        let (mut sxx, mut sxy) = (0.0, 0.0);
        for (p, q) in &pairs {
            let (a, b) = (p.coords - ms, q.coords - mt);
            sxx += a.dot(&b);
            sxy += a.x * b.y - a.y * b.x;
        }
        let angle = sxy.atan2(sxx);
        let r = nalgebra::Rotation2::new(angle);
        let next = Isometry2::from_parts((mt - r * ms).into(), nalgebra::UnitComplex::new(angle));
        let moved = (next.translation.vector - t.translation.vector).norm()
            + (next.rotation.angle() - t.rotation.angle()).abs();
        t = next;
        if moved < 1e-7 {
            break;
        }
    }
    Ok(t)
}

/// A prior pose and the standard deviations that weigh it: along x and y (metres) and in
/// heading (radians).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Prior {
    pub pose: Isometry2<f64>,
    pub sigma: [f64; 3],
}

/// What a pair's residual measures in [`icp_with_prior`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PairMetric {
    /// The distance between the points (two residuals).
    PointToPoint,
    /// The distance along the normal of the target's local line (one residual).
    PointToLine,
}

/// The pose taking `source` into the frame of `target`, from `prior.pose`, minimising the
/// pairs' residuals (`metric`) and the weighted deviation from the prior. Fails when fewer
/// than `min_pairs` points pair up.
pub fn icp_with_prior(
    source: &[Point2<f64>],
    target: &[Point2<f64>],
    prior: Prior,
    metric: PairMetric,
    s: &IcpSettings,
) -> Result<Isometry2<f64>> {
    let tree = target_tree(source, target, 3, s)?;
    // Each target point's line normal, found the first time the point pairs.
    let mut normals: Vec<Option<Vector2<f64>>> = match metric {
        PairMetric::PointToPoint => Vec::new(),
        PairMetric::PointToLine => vec![None; target.len()],
    };
    let (mut x, mut y, mut th) = (
        prior.pose.translation.x,
        prior.pose.translation.y,
        prior.pose.rotation.angle(),
    );
    let w = prior.sigma.map(|v| 1.0 / v.max(1e-9));
    let mut memory: Vec<Option<Memory<2>>> = vec![None; source.len()];
    for it in 0..s.iterations {
        let frac = it as f64 / (s.iterations.max(2) - 1) as f64;
        let max_d = s.max_pair_m * (1.0 - frac * 2.0 / 3.0);
        let t = Isometry2::new(Vector2::new(x, y), th);
        let mut h = nalgebra::Matrix3::<f64>::zeros();
        let mut g = nalgebra::Vector3::<f64>::zeros();
        let mut pairs = 0;
        // The nearest target point of each moved source point (serially: with the answers
        // remembered a scan's queries take less than handing them to a second core).
        let nearest: Vec<(Point2<f64>, Option<usize>)> = source
            .iter()
            .zip(memory.iter_mut())
            .map(|(p, known)| {
                let q = t * p;
                let near = nearest_within(&tree, target.len(), |i| target[i], &q, max_d, known);
                (q, near.map(|(i, _)| i))
            })
            .collect();
        for (p, (q, near)) in source.iter().zip(nearest) {
            let Some(i) = near else { continue };
            let tq = target[i];
            let rp = t.rotation * p.coords;
            // d(q)/d(tx, ty, theta) is [1, 0, -rp.y; 0, 1, rp.x].
            let turn = Vector2::new(-rp.y, rp.x);
            let mut add = |n: Vector2<f64>| {
                let j = nalgebra::Vector3::new(n.x, n.y, n.dot(&turn));
                h += j * j.transpose();
                g += j * n.dot(&(q - tq));
            };
            match metric {
                PairMetric::PointToLine => {
                    add(*normals[i].get_or_insert_with(|| line_normal(target, &tree, i)))
                }
                PairMetric::PointToPoint => {
                    add(Vector2::x());
                    add(Vector2::y());
                }
            }
            pairs += 1;
        }
        if pairs < s.min_pairs {
            return Err(CoreError::invalid(
                "ICP",
                format!(
                    "only {pairs} points pair within {max_d:.2} m (at least {} needed)",
                    s.min_pairs
                ),
            ));
        }
        // The prior: (x - x0) w0, (y - y0) w1, (theta - theta0) w2, in the prior's own axes.
        let c = prior.pose.rotation;
        let d =
            c.inverse() * Vector2::new(x - prior.pose.translation.x, y - prior.pose.translation.y);
        let ax = c * Vector2::x();
        let ay = c * Vector2::y();
        for (axis, dev, wt) in [(ax, d.x, w[0]), (ay, d.y, w[1])] {
            let j = nalgebra::Vector3::new(axis.x, axis.y, 0.0) * wt;
            h += j * j.transpose();
            g += j * dev * wt;
        }
        let dth = (th - prior.pose.rotation.angle() + std::f64::consts::PI)
            .rem_euclid(2.0 * std::f64::consts::PI)
            - std::f64::consts::PI;
        h[(2, 2)] += w[2] * w[2];
        g[2] += w[2] * w[2] * dth;
        let step = planar_step(&h, &g, "ICP")?;
        x += step[0];
        y += step[1];
        th += step[2];
        // 1 um and 1 urad: far under what a radar resolves, and each step pairs anew.
        if step.norm() < 1e-6 {
            break;
        }
    }
    Ok(Isometry2::new(Vector2::new(x, y), th))
}

/// The normal of target point `i`'s local line: the minor principal axis of its six nearest
/// neighbours (itself included).
fn line_normal(target: &[Point2<f64>], tree: &ImmutableKdTree<f64, 2>, i: usize) -> Vector2<f64> {
    let k = std::num::NonZero::new(6.min(target.len())).unwrap_or(std::num::NonZero::<usize>::MIN);
    let p = target[i];
    let near = tree
        .query(&[p.x, p.y])
        .nearest_n::<SquaredEuclidean<f64>>(k)
        .execute();
    let m = near
        .iter()
        .map(|n| target[n.item as usize].coords)
        .sum::<Vector2<f64>>()
        / near.len() as f64;
    let cov = near.iter().fold(nalgebra::Matrix2::zeros(), |a, n| {
        let d = target[n.item as usize].coords - m;
        a + d * d.transpose()
    });
    let e = cov.symmetric_eigen();
    let minor = if e.eigenvalues[0] <= e.eigenvalues[1] {
        0
    } else {
        1
    };
    e.eigenvectors.column(minor).into_owned()
}

/// The Gauss-Newton step `-H^-1 g` of a planar fit on `(tx, ty, theta)`; `what` names the fit
/// when the normal equations are singular.
pub fn planar_step(
    h: &nalgebra::Matrix3<f64>,
    g: &nalgebra::Vector3<f64>,
    what: &str,
) -> Result<nalgebra::Vector3<f64>> {
    h.lu()
        .solve(&(-g))
        .ok_or_else(|| CoreError::invalid(what, "the normal equations are singular"))
}
