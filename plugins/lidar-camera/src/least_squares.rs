//! Least-squares tools shared by the fits: Hartley's point normalisation, the null vector of a
//! homogeneous linear system (the right singular vector of the smallest singular value, as the
//! DLT and Zhang's method need), and Levenberg-Marquardt with a central-difference Jacobian.

use fusemap_core::{CoreError, Result};
use nalgebra::{DMatrix, DVector};

/// Similarity that moves the points' centroid to the origin and their mean distance to
/// `target` (Hartley's normalisation): the centroid and the scale. Fails, naming `what`, when
/// every point is the same.
pub fn normaliser<const D: usize>(
    pts: &[[f64; D]],
    target: f64,
    what: &str,
) -> Result<([f64; D], f64)> {
    let n = pts.len() as f64;
    let mut c = [0.0; D];
    for p in pts {
        for k in 0..D {
            c[k] += p[k] / n;
        }
    }
    let mean: f64 = pts
        .iter()
        .map(|p| (0..D).map(|k| (p[k] - c[k]).powi(2)).sum::<f64>().sqrt())
        .sum::<f64>()
        / n;
    if mean.is_nan() || mean <= 1e-12 {
        return Err(CoreError::invalid(what, "all points coincide"));
    }
    Ok((c, target / mean))
}

/// The unit `x` minimising `|A x|` (`what` names the fit in errors).
pub fn null_vector(a: DMatrix<f64>, what: &str) -> Result<Vec<f64>> {
    let svd = a.svd(false, true);
    let v_t = svd
        .v_t
        .ok_or_else(|| CoreError::invalid(what, "the singular value decomposition failed"))?;
    let (imin, _) = svd
        .singular_values
        .iter()
        .enumerate()
        .min_by(|x, y| x.1.total_cmp(y.1))
        .ok_or_else(|| CoreError::invalid(what, "no singular values"))?;
    Ok(v_t.row(imin).iter().copied().collect())
}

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
