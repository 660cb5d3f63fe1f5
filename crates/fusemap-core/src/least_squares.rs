//! Levenberg-Marquardt with a central-difference Jacobian, for the small nonlinear fits of
//! the plug-ins (camera intrinsics, PnP, the LiDAR-camera edge fit, radar extrinsics): the
//! damped normal equations `(J^T J + lambda diag(J^T J)) d = -J^T r`, `lambda` divided by 10
//! after a step that lowers the cost and multiplied by 10 after one that does not; and the
//! standard deviations a fit's Jacobian gives its parameters.

use nalgebra::{DMatrix, DVector};

/// The central-difference Jacobian of `f` at `p` (`r = f(p)` gives the size).
pub fn jacobian(
    p: &DVector<f64>,
    r: &DVector<f64>,
    f: &impl Fn(&DVector<f64>) -> DVector<f64>,
) -> DMatrix<f64> {
    let mut j = DMatrix::zeros(r.len(), p.len());
    for k in 0..p.len() {
        let h = 1e-6 * p[k].abs().max(1e-3);
        let (mut q, mut s) = (p.clone(), p.clone());
        q[k] += h;
        s[k] -= h;
        j.set_column(k, &((f(&q) - f(&s)) / (2.0 * h)));
    }
    j
}

/// Levenberg-Marquardt with a central-difference Jacobian, up to 300 iterations.
pub fn levenberg_marquardt(
    p: DVector<f64>,
    f: impl Fn(&DVector<f64>) -> DVector<f64>,
) -> DVector<f64> {
    levenberg_marquardt_steps(p, f, 300)
}

/// Levenberg-Marquardt with a central-difference Jacobian, up to `iterations` steps.
pub fn levenberg_marquardt_steps(
    mut p: DVector<f64>,
    f: impl Fn(&DVector<f64>) -> DVector<f64>,
    iterations: usize,
) -> DVector<f64> {
    let mut r = f(&p);
    let mut cost = r.norm_squared();
    let mut lambda = 1e-3;
    for _ in 0..iterations {
        let j = jacobian(&p, &r, &f);
        let jt = j.transpose();
        let (g, h) = (&jt * &r, &jt * &j);
        let mut stepped = false;
        for _ in 0..10 {
            let mut a = h.clone();
            for k in 0..p.len() {
                a[(k, k)] += lambda * h[(k, k)].max(1e-12);
            }
            let Some(d) = a.lu().solve(&(-&g)) else {
                lambda *= 10.0;
                continue;
            };
            let q = &p + &d;
            let rq = f(&q);
            let c = rq.norm_squared();
            if c < cost {
                let small = cost - c < 1e-14 * cost;
                p = q;
                r = rq;
                cost = c;
                lambda = (lambda / 10.0).max(1e-15);
                stepped = !small;
                break;
            }
            lambda *= 10.0;
        }
        if !stepped {
            break;
        }
    }
    p
}

/// The standard deviations of the first `n` parameters at a least-squares solution with
/// Jacobian `j` and residual variance `variance`: the square roots of the diagonal of
/// `variance (J^T J)^-1`, the inverse taken through the eigenvectors of `J^T J`, so a
/// parameter that shares in a direction no residual responds to (an eigenvalue under 1e-12
/// of the largest) gets an infinite deviation and the others the pseudo-inverse's.
pub fn deviations(j: &DMatrix<f64>, variance: f64, n: usize) -> Vec<f64> {
    let j = j.columns(0, n.min(j.ncols()));
    let eig = (j.transpose() * j).symmetric_eigen();
    let largest = eig.eigenvalues.amax();
    (0..j.ncols())
        .map(|k| {
            let mut v = 0.0;
            for (i, &lambda) in eig.eigenvalues.iter().enumerate() {
                let share = eig.eigenvectors[(k, i)];
                if lambda.is_nan() || lambda <= 1e-12 * largest {
                    if share.abs() > 1e-3 {
                        return f64::INFINITY;
                    }
                } else {
                    v += share * share / lambda;
                }
            }
            (v * variance).sqrt()
        })
        .collect()
}
