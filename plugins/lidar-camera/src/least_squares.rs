//! Least-squares tools shared by the linear fits: Hartley's point normalisation and the null
//! vector of a homogeneous linear system (the right singular vector of the smallest singular
//! value, as the DLT and Zhang's method need). Levenberg-Marquardt is
//! `fusemap_core::least_squares`.

use fusemap_core::{CoreError, Result};
use nalgebra::DMatrix;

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
