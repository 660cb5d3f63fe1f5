//! Planar NDT scan matching (Biber and Strasser 2003), the second baseline of seed 003: the
//! target scan is cut into square cells, each cell with three or more points becomes a
//! normal distribution (mean `mu`, covariance `Sigma`, its smaller eigenvalue held at least
//! a hundredth of the larger so a straight wall stays invertible), and the source scan's
//! pose maximises `sum_i exp(-q_i^T Sigma^-1 q_i / 2)`, `q_i = T x_i - mu` over the cell under
//! each moved point and its eight neighbours. Solved by iteratively reweighted Gauss-Newton on
//! `(tx, ty, theta)`: each term weighs `q^T Sigma^-1 q` by its own score.

use crate::icp::planar_step;
use fusemap_core::{CoreError, Result};
use nalgebra::{Isometry2, Matrix2, Matrix3, Point2, Vector2, Vector3};
use std::collections::HashMap;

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

/// The motion taking `source` onto `target`, from `initial`. Fails when the target has no
/// cell of three points or too few source points fall near one.
pub fn ndt(
    source: &[Point2<f64>],
    target: &[Point2<f64>],
    initial: Isometry2<f64>,
    s: &NdtSettings,
) -> Result<Isometry2<f64>> {
    let key = |p: &Point2<f64>| {
        (
            (p.x / s.cell_m).floor() as i64,
            (p.y / s.cell_m).floor() as i64,
        )
    };
    let mut cells: HashMap<(i64, i64), Vec<Point2<f64>>> = HashMap::new();
    for p in target.iter().filter(|p| p.x.is_finite() && p.y.is_finite()) {
        cells.entry(key(p)).or_default().push(*p);
    }
    let normals: HashMap<(i64, i64), (Point2<f64>, Matrix2<f64>)> = cells
        .into_iter()
        .filter(|(_, pts)| pts.len() >= 3)
        .map(|(k, pts)| {
            let n = pts.len() as f64;
            let mu = Point2::from(pts.iter().map(|p| p.coords).sum::<Vector2<f64>>() / n);
            let cov = pts.iter().fold(Matrix2::zeros(), |c, p| {
                let d = p - mu;
                c + d * d.transpose()
            }) / (n - 1.0);
            let e = cov.symmetric_eigen();
            let top = e.eigenvalues.max().max(1e-6);
            let held = e.eigenvalues.map(|v| v.max(0.01 * top));
            let info = e.eigenvectors
                * Matrix2::from_diagonal(&held.map(|v| 1.0 / v))
                * e.eigenvectors.transpose();
            (k, (mu, info))
        })
        .collect();
    if normals.is_empty() {
        return Err(CoreError::invalid(
            "NDT",
            format!("no {} m cell of the target holds three points", s.cell_m),
        ));
    }
    let (mut x, mut y, mut th) = (
        initial.translation.x,
        initial.translation.y,
        initial.rotation.angle(),
    );
    for _ in 0..s.iterations {
        let t = Isometry2::new(Vector2::new(x, y), th);
        let (mut h, mut g, mut pairs) = (Matrix3::<f64>::zeros(), Vector3::<f64>::zeros(), 0usize);
        for p in source {
            let q = t * p;
            let (cx, cy) = key(&q);
            let rp = t.rotation * p.coords;
            let dq = [
                Vector2::new(1.0, 0.0),
                Vector2::new(0.0, 1.0),
                Vector2::new(-rp.y, rp.x),
            ];
            let mut near = false;
            for (mu, info) in (-1..=1)
                .flat_map(|i| (-1..=1).map(move |j| (cx + i, cy + j)))
                .filter_map(|k| normals.get(&k))
            {
                let d = q - mu;
                let m = d.dot(&(info * d));
                let w = (-0.5 * m).exp();
                if w < 1e-6 {
                    continue;
                }
                near = true;
                // The residual `L^T d` with `Sigma^-1 = L L^T` enters only as `info`: the
                // weighted normal equations of `w d^T info d`.
                let jd: Vec<Vector2<f64>> = dq.iter().map(|v| info * v).collect();
                for a in 0..3 {
                    g[a] += w * jd[a].dot(&d);
                    for b in 0..3 {
                        h[(a, b)] += w * dq[b].dot(&jd[a]);
                    }
                }
            }
            pairs += usize::from(near);
        }
        if pairs < s.min_pairs {
            return Err(CoreError::invalid(
                "NDT",
                format!(
                    "only {pairs} points fall near a distribution (at least {} needed)",
                    s.min_pairs
                ),
            ));
        }
        let step = planar_step(&h, &g, "NDT")?;
        x += step[0];
        y += step[1];
        th += step[2];
        if step.norm() < 1e-7 {
            break;
        }
    }
    Ok(Isometry2::new(Vector2::new(x, y), th))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_known_motion_in_front_of_walls_comes_back() {
        // An L of walls and a pillar row, points every 5 cm with a little scatter.
        let mut target = Vec::new();
        for i in 0..200 {
            let s = i as f64 * 0.05;
            let wiggle = 0.01 * (i as f64 * 1.7).sin();
            target.push(Point2::new(s, 3.0 + wiggle));
            target.push(Point2::new(8.0 + wiggle, -2.0 + s * 0.5));
            if i % 40 == 0 {
                for k in 0..8 {
                    target.push(Point2::new(s + 0.02 * k as f64, 0.5 + 0.03 * k as f64));
                }
            }
        }
        let truth = Isometry2::new(Vector2::new(0.2, -0.1), 0.04);
        let source: Vec<Point2<f64>> = target.iter().map(|p| truth.inverse() * p).collect();
        let t = ndt(
            &source,
            &target,
            Isometry2::identity(),
            &NdtSettings::default(),
        )
        .unwrap();
        assert!(
            (t.translation.vector - truth.translation.vector).norm() < 0.01,
            "{t}"
        );
        assert!((t.rotation.angle() - 0.04).abs() < 0.002, "{t}");
        let empty = ndt(
            &source,
            &target[..2],
            Isometry2::identity(),
            &NdtSettings::default(),
        );
        assert!(empty.unwrap_err().to_string().contains("three points"));
    }
}
