//! Rigid (Kabsch) and similarity (Umeyama) fits between point sets, in 2-D or 3-D (seed 000
//! eqs 22-25): centre both sets, take the SVD `U D V^T` of `sum x_i y_i^T`, the rotation
//! `R = V diag(1, .., 1, d) U^T` with `d = det(V U^T)` (so a reflection is never returned),
//! the scale `s = sqrt(sum |y_i|^2 / sum |x_i|^2)` for the similarity (1 for the rigid fit),
//! and `t = mean(y - s R x)`.

use crate::check_pairs;
use crate::mapping::SpatialMapping;
use fusemap_core::{CoreError, Result};
use nalgebra::{DMatrix, SMatrix, SVector};

/// `y = s R x + t`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Similarity<const D: usize> {
    pub rotation: SMatrix<f64, D, D>,
    pub scale: f64,
    pub translation: SVector<f64, D>,
}

impl<const D: usize> SpatialMapping<D> for Similarity<D> {
    fn map(&self, x: &SVector<f64, D>) -> SVector<f64, D> {
        self.rotation * x * self.scale + self.translation
    }
}

/// The rotation and translation best taking `x` onto `y` (Kabsch).
pub fn rigid<const D: usize>(
    x: &[SVector<f64, D>],
    y: &[SVector<f64, D>],
) -> Result<Similarity<D>> {
    procrustes(x, y, false, true)
}

/// The rigid fit for aligning trajectories: as [`rigid`], but collinear points (a straight
/// run) are accepted, the rotation about their line then being the SVD's choice, which moves
/// no point of the line.
pub fn rigid_alignment<const D: usize>(
    x: &[SVector<f64, D>],
    y: &[SVector<f64, D>],
) -> Result<Similarity<D>> {
    procrustes(x, y, false, false)
}

/// The rotation, isotropic scale and translation best taking `x` onto `y` (Umeyama, with
/// seed 000's scale of eq 24).
pub fn similarity<const D: usize>(
    x: &[SVector<f64, D>],
    y: &[SVector<f64, D>],
) -> Result<Similarity<D>> {
    procrustes(x, y, true, true)
}

fn procrustes<const D: usize>(
    x: &[SVector<f64, D>],
    y: &[SVector<f64, D>],
    scaled: bool,
    strict: bool,
) -> Result<Similarity<D>> {
    let what = if scaled {
        "similarity fit"
    } else {
        "rigid fit"
    };
    check_pairs(x, y, D, what)?;
    let n = x.len() as f64;
    let (mx, my) = (
        x.iter().sum::<SVector<f64, D>>() / n,
        y.iter().sum::<SVector<f64, D>>() / n,
    );
    let mut h = SMatrix::<f64, D, D>::zeros();
    let (mut sx, mut sy) = (0.0, 0.0);
    for (a, b) in x.iter().zip(y) {
        let (a, b) = (a - mx, b - my);
        h += a * b.transpose();
        sx += a.norm_squared();
        sy += b.norm_squared();
    }
    if sx <= 1e-24 * n {
        return Err(CoreError::invalid(what, "all source points coincide"));
    }
    // nalgebra's SVD needs a dynamic matrix for a generic dimension.
    let svd = DMatrix::from_fn(D, D, |r, c| h[(r, c)]).svd(true, true);
    let (Some(u), Some(v_t)) = (svd.u, svd.v_t) else {
        return Err(CoreError::invalid(what, "the SVD failed"));
    };
    // The spread must reach D - 1 dimensions: collinear points fix no 3-D rotation.
    let mut sv: Vec<f64> = svd.singular_values.iter().copied().collect();
    sv.sort_by(|a, b| b.total_cmp(a));
    if strict && D >= 3 && sv[D - 2] <= 1e-12 * sv[0] {
        return Err(CoreError::invalid(
            what,
            "the points are collinear: a rotation about their line is free",
        ));
    }
    let v = v_t.transpose();
    let mut fix = DMatrix::<f64>::identity(D, D);
    fix[(D - 1, D - 1)] = (&v * u.transpose()).determinant().signum();
    let r = v * fix * u.transpose();
    let rotation = SMatrix::<f64, D, D>::from_fn(|i, j| r[(i, j)]);
    let scale = if scaled { (sy / sx).sqrt() } else { 1.0 };
    Ok(Similarity {
        rotation,
        scale,
        translation: my - rotation * mx * scale,
    })
}
