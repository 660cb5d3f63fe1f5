//! The affine fit (seed 000 eqs 26-28): `y = A x + t` by linear least squares over the `D (D +
//! 1)` entries, solved through the SVD pseudo-inverse of the design matrix `[x^T 1]`.

use crate::check_pairs;
use crate::mapping::SpatialMapping;
use fusemap_core::{CoreError, Result};
use nalgebra::{DMatrix, SMatrix, SVector};

/// `y = A x + t`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Affine<const D: usize> {
    pub matrix: SMatrix<f64, D, D>,
    pub translation: SVector<f64, D>,
}

impl<const D: usize> SpatialMapping<D> for Affine<D> {
    fn map(&self, x: &SVector<f64, D>) -> SVector<f64, D> {
        self.matrix * x + self.translation
    }
}

/// The least-squares affine map taking `x` onto `y`. Fails when the points do not span `D`
/// dimensions (collinear in 2-D, coplanar in 3-D: the map off their span is free).
pub fn affine<const D: usize>(x: &[SVector<f64, D>], y: &[SVector<f64, D>]) -> Result<Affine<D>> {
    check_pairs(x, y, D + 1, "affine fit")?;
    let n = x.len();
    let design = DMatrix::from_fn(n, D + 1, |i, j| if j < D { x[i][j] } else { 1.0 });
    let target = DMatrix::from_fn(n, D, |i, j| y[i][j]);
    let svd = design.svd(true, true);
    let largest = svd.singular_values.max();
    if svd.singular_values.min() <= 1e-10 * largest {
        return Err(CoreError::invalid(
            "affine fit",
            format!("the points do not span {D} dimensions (collinear or coplanar)"),
        ));
    }
    let a = svd
        .solve(&target, 1e-12 * largest)
        .map_err(|e| CoreError::invalid("affine fit", e))?;
    Ok(Affine {
        matrix: SMatrix::from_fn(|r, c| a[(c, r)]),
        translation: SVector::from_fn(|r, _| a[(D, r)]),
    })
}
