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
fn system<const D: usize>(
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
fn solve_bordered(tall: DMatrix<f64>, m: usize) -> Option<(DMatrix<f64>, DMatrix<f64>)> {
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

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Vector2, Vector3};

    fn warped(n: usize) -> (Vec<Vector2<f64>>, Vec<Vector2<f64>>) {
        let x: Vec<Vector2<f64>> = (0..n)
            .map(|i| {
                let t = i as f64 * 0.7;
                Vector2::new(t.sin() * 0.3 + 0.05 * i as f64, (t * 1.3).cos() * 0.2)
            })
            .collect();
        let y = x
            .iter()
            .map(|p| Vector2::new(p.x + 0.02 * (9.0 * p.y).sin(), p.y * 1.1 + 0.3))
            .collect();
        (x, y)
    }

    #[test]
    fn p_one_interpolates_and_p_zero_is_the_affine_fit() {
        let (x, y) = warped(20);
        let s = ThinPlateSpline::fit(&x, &y, 1.0).unwrap();
        assert!(s.residuals(&x, &y).iter().all(|r| *r < 1e-9));
        let a = affine(&x, &y).unwrap();
        let z = ThinPlateSpline::fit(&x, &y, 0.0).unwrap();
        let q = Vector2::new(0.1, -0.05);
        assert!((z.map(&q) - a.map(&q)).norm() < 1e-12);
        // And the limit: a tiny p gives the affine map to 1e-6 of its scale.
        let t = ThinPlateSpline::fit(&x, &y, 1e-9).unwrap();
        assert!(
            (t.map(&q) - a.map(&q)).norm() < 1e-6,
            "{}",
            (t.map(&q) - a.map(&q)).norm()
        );
    }

    #[test]
    fn an_affine_map_is_reproduced_exactly_at_any_p() {
        let x: Vec<Vector3<f64>> = (0..15)
            .map(|i| {
                let t = i as f64;
                Vector3::new(t.sin(), (1.7 * t).cos(), 0.1 * t)
            })
            .collect();
        let y: Vec<Vector3<f64>> = x
            .iter()
            .map(|p| Vector3::new(2.0 * p.x + p.z, p.y - 1.0, 0.5 * p.z + p.x))
            .collect();
        let s = ThinPlateSpline::fit(&x, &y, 0.7).unwrap();
        assert!(s.residuals(&x, &y).iter().all(|r| *r < 1e-9));
        let q = Vector3::new(0.3, 0.2, -0.4);
        assert!((s.map(&q) - Vector3::new(0.6 - 0.4, 0.2 - 1.0, -0.2 + 0.3)).norm() < 1e-9);
    }

    #[test]
    fn the_shifted_cholesky_solve_equals_the_lu_of_the_bordered_system() {
        let (x, y) = warped(30);
        let (o, r) = (x.iter().sum::<Vector2<f64>>() / 30.0, 0.2);
        let x: Vec<Vector2<f64>> = x.iter().map(|a| (a - o) / r).collect();
        let mut kernel: Vec<f64> = (0..30)
            .flat_map(|j| (j + 1..30).map(move |i| (i, j)))
            .map(|(i, j)| (x[i] - x[j]).norm_squared())
            .collect();
        basis_of_squared::<2>(&mut kernel);
        for lambda in [0.0, 0.07, 3.0] {
            // Unshifted, the basis matrix is indefinite: Cholesky fails and LU solves.
            let mut square = system(&x, &y, &kernel, lambda, 0.0)
                .rows(0, 30)
                .into_owned();
            assert!(!cholesky::factor(square.as_mut_slice(), 30, 30));
            let (w0, a0) = solve_bordered(system(&x, &y, &kernel, lambda, 0.0), 3).unwrap();
            let (w1, a1) = solve_bordered(system(&x, &y, &kernel, lambda, 500.0), 3).unwrap();
            assert!(
                (w0 - w1).amax() < 1e-9 && (a0 - a1).amax() < 1e-9,
                "lambda {lambda}"
            );
        }
    }

    #[test]
    fn repeated_points_and_collinear_sets_are_refused() {
        let (mut x, y) = warped(8);
        x[5] = x[2];
        let e = ThinPlateSpline::fit(&x, &y, 0.5).unwrap_err();
        assert!(e.to_string().contains("repeated"), "{e}");
        let line: Vec<Vector2<f64>> = (0..6).map(|i| Vector2::new(i as f64, 0.0)).collect();
        let e = ThinPlateSpline::fit(&line, &line, 0.5).unwrap_err();
        assert!(e.to_string().contains("span"), "{e}");
    }
}
