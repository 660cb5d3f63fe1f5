//! How far a refined extrinsic can be trusted, from the fit itself: the standard deviation of
//! each axis from the Gauss-Newton Hessian, `C = s^2 (J^T J)^-1` with `s^2 = |r|^2 / (m - n)`
//! the residual variance of `m` residuals and `n` parameters (the residuals of the edge
//! points alone, without the prior that holds the fit to its start), and the axes those
//! deviations leave unfixed.
//!
//! `J` is taken in a local frame of the result: rotations about the camera's own axes (x
//! right, y down, z along the line of sight) and translations along them, so each deviation
//! reads as "how well the edges fix this axis". Neighbouring edge points are not independent
//! (a straight edge's points share its image line), so the deviations are lower bounds.

use fusemap_core::least_squares::deviations;
use nalgebra::{DMatrix, DVector};
use serde::Serialize;

/// Standard deviations of a refined extrinsic, about and along the camera's axes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Uncertainty {
    /// About x, y, z, degrees.
    pub rotation_deg: [f64; 3],
    /// Along x, y, z, metres.
    pub translation_m: [f64; 3],
    /// The silhouettes' outline offset, degrees of azimuth (when the scenes have
    /// silhouettes).
    pub outline_deg: Option<f64>,
}

/// The deviations from the Jacobian `j` (columns: rotation about x, y, z in radians,
/// translation along x, y, z in metres, then the outline offset in radians when `outline` is
/// true) and residuals `r` at the solution; `None` when there are no more residuals than
/// parameters. The inverse is taken through the eigenvectors of `J^T J`
/// ([`deviations`]): an axis no residual fixes has an infinite deviation.
pub fn uncertainty(j: &DMatrix<f64>, r: &DVector<f64>, outline: bool) -> Option<Uncertainty> {
    let n = if outline { 7 } else { 6 };
    let m = r.len();
    if m <= n {
        return None;
    }
    let sd = deviations(j, r.norm_squared() / (m - n) as f64, n);
    Some(Uncertainty {
        rotation_deg: [sd[0].to_degrees(), sd[1].to_degrees(), sd[2].to_degrees()],
        translation_m: [sd[3], sd[4], sd[5]],
        outline_deg: outline.then(|| sd[6].to_degrees()),
    })
}

/// The axes the edges leave unfixed: those whose deviation exceeds the starting extrinsic's
/// expected error (`start_deg`, `start_m`), where the result says no more than the start did.
/// Every axis when there is no uncertainty at all (a singular fit).
pub fn unobservable(u: Option<&Uncertainty>, start_deg: f64, start_m: f64) -> Vec<String> {
    let axes = ["x (right)", "y (down)", "z (line of sight)"];
    let Some(u) = u else {
        return ["rotation", "translation"]
            .iter()
            .flat_map(|what| axes.iter().map(move |a| format!("{what} about/along {a}")))
            .collect();
    };
    let rotations = u
        .rotation_deg
        .iter()
        .zip(axes)
        .filter(|(sd, _)| sd.is_nan() || **sd > start_deg)
        .map(|(sd, a)| format!("rotation about {a} (+-{sd:.2} deg)"));
    let translations = u
        .translation_m
        .iter()
        .zip(axes)
        .filter(|(sd, _)| sd.is_nan() || **sd > start_m)
        .map(|(sd, a)| format!("translation along {a} (+-{:.0} mm)", sd * 1e3));
    rotations.chain(translations).collect()
}
