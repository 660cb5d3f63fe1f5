//! Umeyama's least-squares similarity between two point sets (Umeyama 1991): with `mu_x`,
//! `mu_y` the means, `sigma_x^2` the mean squared distance of `x` from its mean and
//! `U D V^T` the SVD of the cross-covariance `sum (y_i - mu_y)(x_i - mu_x)^T / n`, the rotation
//! is `R = U S V^T` with `S = diag(1, 1, -1)` where `det U det V < 0` (never a reflection),
//! the scale `c = tr(D S) / sigma_x^2` (or 1 for the rigid fit, which is then Kabsch's), and
//! `t = mu_y - c R mu_x`. The trajectory alignment of evo and the ICP step use it.

use fusemap_core::{CoreError, Pose, Result};
use nalgebra::{Matrix3, Rotation3, Translation3, UnitQuaternion, Vector3};

/// `(R, t)` as a pose and `c`, best taking `x` onto `y` (`c = 1` unless `with_scale`); `what`
/// names the fit in errors, which are refused for unequal or empty sets, non-finite
/// coordinates, an `x` that does not spread and a cross-covariance without a finite SVD.
/// The rotation is built from the SVD's orthonormal factors directly (no iterative
/// projection, which does not end on a half-turn).
pub fn umeyama(
    x: &[Vector3<f64>],
    y: &[Vector3<f64>],
    with_scale: bool,
    what: &str,
) -> Result<(Pose, f64)> {
    if x.len() != y.len() || x.is_empty() {
        return Err(CoreError::invalid(
            what,
            format!(
                "{} and {} points: equal, non-empty sets needed",
                x.len(),
                y.len()
            ),
        ));
    }
    if !x.iter().chain(y).all(|v| v.iter().all(|c| c.is_finite())) {
        return Err(CoreError::invalid(what, "a coordinate is not finite"));
    }
    let n = x.len() as f64;
    let (mx, my) = (
        x.iter().sum::<Vector3<f64>>() / n,
        y.iter().sum::<Vector3<f64>>() / n,
    );
    let sigma_x = x.iter().map(|v| (v - mx).norm_squared()).sum::<f64>() / n;
    if sigma_x <= 0.0 {
        return Err(CoreError::invalid(
            what,
            "the points do not spread: nothing to align",
        ));
    }
    let cov = x.iter().zip(y).fold(Matrix3::zeros(), |c, (a, b)| {
        c + (b - my) * (a - mx).transpose()
    }) / n;
    let svd = cov
        .try_svd(true, true, 1e-15, 10_000)
        .filter(|s| s.singular_values.iter().all(|v| v.is_finite()));
    let Some((Some(u), Some(v_t), singular)) = svd.map(|s| (s.u, s.v_t, s.singular_values)) else {
        return Err(CoreError::invalid(what, "the cross-covariance has no SVD"));
    };
    let mut s = Matrix3::identity();
    if u.determinant() * v_t.determinant() < 0.0 {
        s[(2, 2)] = -1.0;
    }
    let r = u * s * v_t;
    let c = if with_scale {
        (Matrix3::from_diagonal(&singular) * s).trace() / sigma_x
    } else {
        1.0
    };
    let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(r));
    Ok((
        Pose::from_parts(Translation3::from(my - r * mx * c), rotation),
        c,
    ))
}
