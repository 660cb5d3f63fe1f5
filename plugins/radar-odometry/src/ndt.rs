//! Planar NDT scan matching (Biber and Strasser 2003), the second baseline of seed 003: the
//! target scan is cut into square cells, each cell with three or more points becomes a
//! normal distribution (mean `mu`, covariance `Sigma`, its smaller eigenvalue held at least
//! a hundredth of the larger so a straight wall stays invertible), and the source scan's
//! pose maximises `sum_i exp(-q_i^T Sigma^-1 q_i / 2)`, `q_i = T x_i - mu` over the four
//! cells whose centres are nearest each moved point (the 2 x 2 block around it: a point near a
//! cell's edge also sees the cell across it). Solved by iteratively reweighted Gauss-Newton on
//! `(tx, ty, theta)`: each term weighs `q^T Sigma^-1 q` by its own score, and a step that
//! lowers the score is halved (a backtracking line search, as Magnusson 2009 uses one).

use crate::icp::planar_step;
use fusemap_core::{CoreError, Result};
use nalgebra::{Isometry2, Matrix2, Matrix2x3, Matrix3, Point2, Vector2, Vector3};
use rayon::prelude::*;
use std::collections::HashMap;

/// The cells' hash maps: foldhash with a fixed seed, several times cheaper than the standard
/// library's SipHash on integer keys (the lookups were a tenth of NDT's time) and the same
/// from run to run, so the distributions come out in the same order every time.
type CellMap<V> = HashMap<(i64, i64), V, foldhash::fast::FixedState>;

/// How NDT cuts and iterates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NdtSettings {
    /// Cell side, metres.
    pub cell_m: f64,
    pub iterations: usize,
    /// Fewest source points that must fall near a distribution.
    pub min_pairs: usize,
}

impl Default for NdtSettings {
    fn default() -> Self {
        NdtSettings {
            cell_m: 1.0,
            iterations: 50,
            min_pairs: 6,
        }
    }
}

/// The target's normal distributions, and for every 2 x 2 block of cells the distributions
/// in it (so a moved source point needs one lookup).
struct Distributions {
    cell_m: f64,
    mean: Vec<Point2<f64>>,
    /// `Sigma^-1` of each distribution.
    info: Vec<Matrix2<f64>>,
    near: CellMap<Vec<usize>>,
}

/// The score of a pose, `sum exp(-m / 2)` with `m = q^T Sigma^-1 q`, the normal equations of
/// its reweighted Gauss-Newton step, and how many source points fall near a distribution.
#[derive(Default)]
struct Evaluation {
    score: f64,
    h: Matrix3<f64>,
    g: Vector3<f64>,
    pairs: usize,
}

impl Distributions {
    fn key(&self, p: &Point2<f64>) -> (i64, i64) {
        (
            (p.x / self.cell_m).floor() as i64,
            (p.y / self.cell_m).floor() as i64,
        )
    }

    /// The lower-left corner of cell `key`.
    fn corner_of(&self, key: (i64, i64)) -> Vector2<f64> {
        Vector2::new(key.0 as f64, key.1 as f64) * self.cell_m
    }

    /// The key of the 2 x 2 block of cells whose centres are nearest `p`: `(i, j)` is the
    /// block of cells `i, i + 1` by `j, j + 1`.
    fn corner(&self, p: &Point2<f64>) -> (i64, i64) {
        (
            (p.x / self.cell_m - 0.5).floor() as i64,
            (p.y / self.cell_m - 0.5).floor() as i64,
        )
    }

    fn new(target: &[Point2<f64>], cell_m: f64) -> Result<Self> {
        let mut d = Distributions {
            cell_m,
            mean: Vec::new(),
            info: Vec::new(),
            near: CellMap::default(),
        };
        // Each cell's count and first and second moments, taken about the cell's corner so
        // that kilometre coordinates do not swamp centimetre spreads.
        let mut cells: CellMap<(usize, Vector2<f64>, Matrix2<f64>)> = CellMap::default();
        for p in target.iter().filter(|p| p.x.is_finite() && p.y.is_finite()) {
            let key = d.key(p);
            let q = p.coords - d.corner_of(key);
            let (n, sum, outer) = cells.entry(key).or_default();
            *n += 1;
            *sum += q;
            *outer += q * q.transpose();
        }
        for ((cx, cy), (count, sum, outer)) in cells.into_iter().filter(|(_, c)| c.0 >= 3) {
            let n = count as f64;
            let centre = sum / n;
            let mu = Point2::from(d.corner_of((cx, cy)) + centre);
            let cov = (outer - centre * sum.transpose()) / (n - 1.0);
            let e = cov.symmetric_eigen();
            let top = e.eigenvalues.max().max(1e-6);
            let held = e.eigenvalues.map(|v| v.max(0.01 * top));
            d.info.push(
                e.eigenvectors
                    * Matrix2::from_diagonal(&held.map(|v| 1.0 / v))
                    * e.eigenvectors.transpose(),
            );
            d.mean.push(mu);
            let index = d.mean.len() - 1;
            for (i, j) in [(-1, -1), (-1, 0), (0, -1), (0, 0)] {
                d.near.entry((cx + i, cy + j)).or_default().push(index);
            }
        }
        if d.mean.is_empty() {
            return Err(CoreError::invalid(
                "NDT",
                format!("no {cell_m} m cell of the target holds three points"),
            ));
        }
        Ok(d)
    }

    /// The score and normal equations of `source` moved by `t`, its points in parallel.
    fn evaluate(&self, source: &[Point2<f64>], t: &Isometry2<f64>) -> Evaluation {
        source
            .par_iter()
            .with_min_len(128)
            .fold(Evaluation::default, |e, p| self.add_point(e, p, t))
            .reduce(Evaluation::default, |a, b| Evaluation {
                score: a.score + b.score,
                h: a.h + b.h,
                g: a.g + b.g,
                pairs: a.pairs + b.pairs,
            })
    }

    /// `e` with the terms of source point `p` moved by `t`.
    fn add_point(&self, mut e: Evaluation, p: &Point2<f64>, t: &Isometry2<f64>) -> Evaluation {
        let q = t * p;
        let Some(near) = self.near.get(&self.corner(&q)) else {
            return e;
        };
        let rp = t.rotation * p.coords;
        // d(q)/d(tx, ty, theta).
        let j = Matrix2x3::new(1.0, 0.0, -rp.y, 0.0, 1.0, rp.x);
        let mut paired = false;
        for &c in near {
            let (d, info) = (q - self.mean[c], &self.info[c]);
            let m = d.dot(&(info * d));
            // exp(-m / 2) under 1e-6: too far to count (and its exp never taken).
            if m > 27.6 {
                continue;
            }
            let w = (-0.5 * m).exp();
            paired = true;
            e.score += w;
            // The residual `L^T d` with `Sigma^-1 = L L^T` enters only as `info`: the
            // weighted normal equations of `w d^T info d`.
            let jt_info = j.transpose() * info;
            e.g += w * jt_info * d;
            e.h += w * jt_info * j;
        }
        e.pairs += usize::from(paired);
        e
    }
}

/// The motion taking `source` onto `target`, from `initial`. Each Gauss-Newton step is
/// halved until the score does not fall (at most eight times; then the pose is a maximum and
/// the iteration stops), so a step can never run away from the distributions. Fails when the
/// target has no cell of three points or too few source points fall near one.
pub fn ndt(
    source: &[Point2<f64>],
    target: &[Point2<f64>],
    initial: Isometry2<f64>,
    s: &NdtSettings,
) -> Result<Isometry2<f64>> {
    let d = Distributions::new(target, s.cell_m)?;
    let x = Vector3::new(
        initial.translation.x,
        initial.translation.y,
        initial.rotation.angle(),
    );
    Ok(pose(&ascend(source, &d, x, s)?))
}

fn pose(x: &Vector3<f64>) -> Isometry2<f64> {
    Isometry2::new(x.xy(), x.z)
}

/// The reweighted Gauss-Newton ascent of the score from `x`.
fn ascend(
    source: &[Point2<f64>],
    d: &Distributions,
    mut x: Vector3<f64>,
    s: &NdtSettings,
) -> Result<Vector3<f64>> {
    let mut at = d.evaluate(source, &pose(&x));
    for _ in 0..s.iterations {
        if at.pairs < s.min_pairs {
            return Err(CoreError::invalid(
                "NDT",
                format!(
                    "only {} points fall near a {} m distribution (at least {} needed)",
                    at.pairs, d.cell_m, s.min_pairs
                ),
            ));
        }
        let mut step = planar_step(&at.h, &at.g, "NDT")?;
        let better = (0..8).find_map(|_| {
            let next = d.evaluate(source, &pose(&(x + step)));
            let ok = next.score >= at.score && step.iter().all(|v| v.is_finite());
            if !ok {
                step *= 0.5;
            }
            ok.then_some(next)
        });
        let Some(next) = better else { break };
        x += step;
        at = next;
        // 0.1 mm and 0.1 mrad (5 mm at 50 m), far under what a radar resolves: the
        // reweighted steps shrink slowly near the maximum, and stopping at 10 um took 35.0
        // score evaluations a scan on the development drive against 26.2 (and 19.4 against
        // 15.6 m ATE there, a sign of how flat the score is, not of better convergence).
        if step.norm() < 1e-4 {
            break;
        }
    }
    Ok(x)
}
