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
use crate::mapping::SpatialMapping;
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

/// The radial basis of the squared Laplacian in `D` dimensions at distance `r`.
fn green<const D: usize>(r: f64) -> f64 {
    match D {
        2 if r > 0.0 => r * r * (r * r).ln(),
        2 => 0.0,
        _ => -r,
    }
}

impl<const D: usize> ThinPlateSpline<D> {
    /// Fits the spline taking `x` onto `y` with data weight `p` (2-D or 3-D). Fails for
    /// fewer than `D + 1` pairs, repeated source points, points that do not span `D`
    /// dimensions, or a singular system.
    pub fn fit(x: &[SVector<f64, D>], y: &[SVector<f64, D>], p: f64) -> Result<Self> {
        const WHAT: &str = "thin-plate spline";
        if !(2..=3).contains(&D) {
            return Err(CoreError::invalid(WHAT, "only 2-D and 3-D splines"));
        }
        check_pairs(x, y, D + 1, WHAT)?;
        let scale = x
            .iter()
            .map(|a| (a - x[0]).norm())
            .fold(0.0, f64::max)
            .max(f64::MIN_POSITIVE);
        for (i, a) in x.iter().enumerate() {
            if x[i + 1..].iter().any(|b| (a - b).norm() <= 1e-12 * scale) {
                return Err(CoreError::invalid(
                    WHAT,
                    format!("source point {i} is repeated: the spline would need two values there"),
                ));
            }
        }
        let origin = x.iter().sum::<SVector<f64, D>>() / x.len() as f64;
        let radius =
            (x.iter().map(|a| (a - origin).norm_squared()).sum::<f64>() / x.len() as f64).sqrt();
        let x: Vec<SVector<f64, D>> = x.iter().map(|a| (a - origin) / radius).collect();
        // The standardised sources' covariance: every axis must carry spread, or the affine
        // part (and the system) is singular.
        let cov = x
            .iter()
            .fold(SMatrix::<f64, D, D>::zeros(), |c, a| c + a * a.transpose());
        let cov = DMatrix::from_fn(D, D, |i, j| cov[(i, j)]);
        if cov.symmetric_eigenvalues().min() <= 1e-10 * x.len() as f64 {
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
                weights: vec![SVector::zeros(); x.len()],
                centres: x,
                matrix: linear.matrix,
                translation: linear.translation,
            });
        }
        let (n, m) = (x.len(), D + 1);
        let lambda = (1.0 - p) / p;
        let mut a = DMatrix::zeros(n + m, n + m);
        let mut b = DMatrix::zeros(n + m, D);
        for i in 0..n {
            for j in 0..i {
                let g = green::<D>((x[i] - x[j]).norm());
                a[(i, j)] = g;
                a[(j, i)] = g;
            }
            a[(i, i)] = lambda;
            for c in 0..D {
                a[(i, n + c)] = x[i][c];
                a[(n + c, i)] = x[i][c];
                b[(i, c)] = y[i][c];
            }
            a[(i, n + D)] = 1.0;
            a[(n + D, i)] = 1.0;
        }
        let s = a
            .lu()
            .solve(&b)
            .filter(|s| s.iter().all(|v| v.is_finite()))
            .ok_or_else(|| CoreError::invalid(WHAT, "the spline's system is singular"))?;
        Ok(ThinPlateSpline {
            origin,
            radius,
            centres: x,
            weights: (0..n).map(|i| SVector::from_fn(|k, _| s[(i, k)])).collect(),
            matrix: SMatrix::from_fn(|r, c| s[(n + c, r)]),
            translation: SVector::from_fn(|r, _| s[(n + D, r)]),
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
        let x = &((x - self.origin) / self.radius);
        let bend = self
            .centres
            .iter()
            .zip(&self.weights)
            .fold(SVector::zeros(), |acc, (c, w)| {
                acc + w * green::<D>((x - c).norm())
            });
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
