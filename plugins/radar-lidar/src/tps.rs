//! The thin-plate spline (seed 000 eq 29): the map `g` minimising
//! `p sum |y_i - g(x_i)|^2 + (1 - p) J(g)`, `J` the bending energy. Its minimiser is
//! `g(x) = sum_j w_j phi(|x - x_j|) + A x + t` with `phi` the radial basis of the squared
//! Laplacian, for which the bending energy is proportional to `sum w_i^T w_j phi_ij`; setting
//! the gradient to zero gives the closed form
//!
//! ```text
//! [ Phi + lambda I   P ] [ w ]   [ y ]
//! [ P^T              0 ] [ a ] = [ 0 ],   lambda = (1 - p) / p,   P = [x_i^T 1]
//! ```
//!
//! so `p = 1` interpolates and `p -> 0` leaves only the affine least-squares fit, which `p = 0`
//! returns exactly. The basis is MATLAB's `tpaps` one, `phi = r^2 ln r^2` in 2-D (and `-r` in
//! 3-D), and the spline is fitted in standardised coordinates, `x' = (x - c) / s` with `c`
//! the sources' centroid and `s` their RMS distance from it: the balance between the two
//! terms, and so the meaning of `p`, then does not depend on the unit or the size of the
//! workspace (in metres, a workspace of tens of centimetres would crowd every useful `p` above
//! 0.99). Scaling the targets changes both terms alike. scipy's
//! `RBFInterpolator(kernel='thin_plate_spline', smoothing=s)` (basis `r^2 ln r`) on the same
//! standardised sources is the same 2-D spline with `smoothing = lambda / 2`.

use crate::affine::affine;
use crate::check_pairs;
use crate::cholesky;
use crate::mapping::SpatialMapping;
use crate::tps_basis::basis_of_squared;
use fusemap_core::{CoreError, Result};
use nalgebra::{DMatrix, SMatrix, SVector};

/// A fitted thin-plate spline.
#[derive(Debug, Clone, PartialEq)]
pub struct ThinPlateSpline<const D: usize> {
    /// The sources' centroid and RMS radius: centres and queries are standardised by them.
    origin: SVector<f64, D>,
    radius: f64,
    /// Standardised sources.
    centres: Vec<SVector<f64, D>>,
    /// One weight vector per centre.
    weights: Vec<SVector<f64, D>>,
    matrix: SMatrix<f64, D, D>,
    translation: SVector<f64, D>,
}

/// The spline's system as [`solve_bordered`] takes it, for standardised sources `x`, targets
/// `y`, the basis of every pair `i > j` column by column in `kernel`, weight `lambda` and
/// shift `c`.
pub fn system<const D: usize>(
    x: &[SVector<f64, D>],
    y: &[SVector<f64, D>],
    kernel: &[f64],
    lambda: f64,
    c: f64,
) -> DMatrix<f64> {
    let n = x.len();
    let mut tall = DMatrix::zeros(n + 2 * D + 1, n);
    let mut pairs = kernel.iter();
    for j in 0..n {
        tall[(j, j)] = lambda + c * (x[j].norm_squared() + 1.0);
        for (i, g) in (j + 1..n).zip(&mut pairs) {
            tall[(i, j)] = g + c * (x[i].dot(&x[j]) + 1.0);
        }
        for k in 0..D {
            tall[(n + k, j)] = x[j][k];
            tall[(n + D + 1 + k, j)] = y[j][k];
        }
        tall[(n + D, j)] = 1.0;
    }
    tall
}

/// Solves the bordered system `[K P; P^T 0] [w; a] = [y; 0]` of a spline with `n x n` basis
/// matrix `K` (`lambda` on its diagonal) and `n x m` polynomial block `P` of full column rank.
/// `tall` holds, column-major with `n` columns, the lower triangle of `M = K + c P P^T` in its
/// first `n` rows, then `P^T`, then `y^T`.
///
/// `K` is positive definite only on the null space of `P^T` (the basis is conditionally
/// positive definite of order 2), but every solution has `P^T w = 0`, so `M` may stand in
/// for `K` without changing `w` or `a`. With `c` large against `K`'s scale, `M` is positive
/// definite: with `M = L L^T`, `B = L^-1 P` and `z = L^-1 y`, the Schur complement gives
/// `a = (B^T B)^-1 B^T z` and `w = L^-T (z - B a)`, about half the work of an LU of the whole
/// system. Where Cholesky fails, the LU of the bordered system decides.
pub fn solve_bordered(tall: DMatrix<f64>, m: usize) -> Option<(DMatrix<f64>, DMatrix<f64>)> {
    let (rows, n) = tall.shape();
    let d = rows - n - m;
    let mut l = tall.clone();
    if cholesky::factor(l.as_mut_slice(), rows, n) {
        let (bt, zt) = (l.rows(n, m), l.rows(n + m, d));
        let a = (bt * bt.transpose())
            .cholesky()?
            .solve(&(bt * zt.transpose()));
        let mut w = (zt - a.transpose() * bt).transpose();
        for mut c in w.column_iter_mut() {
            cholesky::solve_upper(l.as_slice(), rows, n, c.as_mut_slice());
        }
        return Some((w, a));
    }
    let mut full = DMatrix::zeros(n + m, n + m);
    full.view_mut((0, 0), (n + m, n))
        .copy_from(&tall.rows(0, n + m));
    full.fill_upper_triangle_with_lower_triangle();
    let mut rhs = DMatrix::zeros(n + m, d);
    rhs.rows_mut(0, n)
        .copy_from(&tall.rows(n + m, d).transpose());
    let s = full.lu().solve(&rhs)?;
    Some((s.rows(0, n).into_owned(), s.rows(n, m).into_owned()))
}

impl<const D: usize> ThinPlateSpline<D> {
    /// Fits the spline taking `x` onto `y` with data weight `p` (2-D or 3-D). Fails for `p`
    /// outside `[0, 1]`, fewer than `D + 1` pairs, repeated source points, points that do not
    /// span `D` dimensions, or a singular system.
    pub fn fit(x: &[SVector<f64, D>], y: &[SVector<f64, D>], p: f64) -> Result<Self> {
        const WHAT: &str = "thin-plate spline";
        if !(2..=3).contains(&D) {
            return Err(CoreError::invalid(WHAT, "only 2-D and 3-D splines"));
        }
        if !(0.0..=1.0).contains(&p) {
            return Err(CoreError::invalid(
                WHAT,
                format!("p must lie in [0, 1], got {p}"),
            ));
        }
        check_pairs(x, y, D + 1, WHAT)?;
        let n = x.len();
        let origin = x.iter().sum::<SVector<f64, D>>() / n as f64;
        let radius = (x.iter().map(|a| (a - origin).norm_squared()).sum::<f64>() / n as f64).sqrt();
        let x: Vec<SVector<f64, D>> = x.iter().map(|a| (a - origin) / radius).collect();
        // Squared distances of every pair (i > j), column by column: the repeated-point check,
        // then the basis matrix's lower triangle. `reach` bounds them all.
        let reach = 4.0 * x.iter().map(|a| a.norm_squared()).fold(0.0, f64::max);
        let mut kernel = Vec::with_capacity(n * (n - 1) / 2);
        for (j, a) in x.iter().enumerate() {
            kernel.extend(x[j + 1..].iter().map(|b| (a - b).norm_squared()));
        }
        let tiny = 1e-24 * reach;
        let repeated = if radius <= 0.0 {
            Some(1)
        } else if kernel.iter().fold(false, |hit, q| hit | (*q <= tiny)) {
            (1..n).find(|&i| x[..i].iter().any(|b| (x[i] - b).norm_squared() <= tiny))
        } else {
            None
        };
        if let Some(i) = repeated {
            return Err(CoreError::invalid(
                WHAT,
                format!("source point {i} is repeated: the spline would need two values there"),
            ));
        }
        // The standardised sources' covariance: every axis must carry spread, or the affine
        // part (and the system) is singular.
        let cov = x
            .iter()
            .fold(SMatrix::<f64, D, D>::zeros(), |c, a| c + a * a.transpose());
        let cov = DMatrix::from_fn(D, D, |i, j| cov[(i, j)]);
        let spread = cov.symmetric_eigenvalues().min();
        if spread <= 1e-10 * n as f64 {
            return Err(CoreError::invalid(
                WHAT,
                format!("the source points do not span {D} dimensions (collinear or coplanar)"),
            ));
        }
        if p <= 0.0 {
            let linear = affine(&x, y).map_err(|e| CoreError::invalid(WHAT, e.to_string()))?;
            return Ok(ThinPlateSpline {
                origin,
                radius,
                weights: vec![SVector::zeros(); n],
                centres: x,
                matrix: linear.matrix,
                translation: linear.translation,
            });
        }
        basis_of_squared::<D>(&mut kernel);
        // M = K + c P P^T (see `solve_bordered`), c large against the basis' scale (bounded by
        // its value at `reach`, or 1/e, its largest magnitude below) and the spread of the
        // sources.
        let lambda = (1.0 - p) / p;
        let mut scale = [reach];
        basis_of_squared::<D>(&mut scale);
        let c = lambda.max(scale[0].abs()).max(1.0) * n as f64 / spread;
        let (w, a) = solve_bordered(system(&x, y, &kernel, lambda, c), D + 1)
            .filter(|(w, a)| w.iter().chain(a.iter()).all(|v| v.is_finite()))
            .ok_or_else(|| CoreError::invalid(WHAT, "the spline's system is singular"))?;
        Ok(ThinPlateSpline {
            origin,
            radius,
            centres: x,
            weights: (0..n).map(|i| SVector::from_fn(|k, _| w[(i, k)])).collect(),
            matrix: SMatrix::from_fn(|r, c| a[(c, r)]),
            translation: SVector::from_fn(|r, _| a[(D, r)]),
        })
    }

    /// The spline's affine part `(A, t)` in the original coordinates.
    pub fn affine_part(&self) -> (SMatrix<f64, D, D>, SVector<f64, D>) {
        let a = self.matrix / self.radius;
        (a, self.translation - a * self.origin)
    }
}

impl<const D: usize> SpatialMapping<D> for ThinPlateSpline<D> {
    fn map(&self, x: &SVector<f64, D>) -> SVector<f64, D> {
        const CHUNK: usize = 64;
        let x = &((x - self.origin) / self.radius);
        let mut bend = SVector::zeros();
        let mut basis = [0.0; CHUNK];
        for (centres, weights) in self.centres.chunks(CHUNK).zip(self.weights.chunks(CHUNK)) {
            let basis = &mut basis[..centres.len()];
            for (q, c) in basis.iter_mut().zip(centres) {
                *q = (x - c).norm_squared();
            }
            basis_of_squared::<D>(basis);
            for (g, w) in basis.iter().zip(weights) {
                bend += w * *g;
            }
        }
        bend + self.matrix * x + self.translation
    }
}
