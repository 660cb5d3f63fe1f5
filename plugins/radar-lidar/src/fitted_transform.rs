//! A mapping fitted on every pair, as a user takes it away: the 4 x 4 homogeneous matrix
//! `[[A, t], [0, 1]]` of `y = A x + t` (2-D pairs fill its x-y block, z passes through), the
//! similarity's scale, and how well it fits the pairs it was fitted on. A thin-plate spline
//! is not a matrix: its affine part is written, with how far its bending moves the pairs from
//! that part.

use crate::affine::affine;
use crate::mapping::{Model, SpatialMapping};
use crate::procrustes::{rigid, similarity};
use crate::tps::ThinPlateSpline;
use fusemap_core::Result;
use nalgebra::{SMatrix, SVector};
use serde::Serialize;

/// One model fitted on all pairs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FittedTransform {
    pub model: &'static str,
    /// `[[A, t], [0, 1]]`, row by row; for the spline, its affine part.
    pub matrix_4x4: [[f64; 4]; 4],
    /// The similarity's isotropic scale (1 for the rigid fit); absent for the others.
    pub scale: Option<f64>,
    /// RMS of `|map(x_i) - y_i|` over the pairs it was fitted on, metres: a training error,
    /// not a test of the fit (the random divisions give that).
    pub rms_on_fitted_pairs_m: f64,
    /// The spline only: RMS of how far it moves the pairs from its affine part, metres.
    pub bending_rms_m: Option<f64>,
}

impl FittedTransform {
    /// `model` fitted taking `x` onto `y` (the spline with its own `p`).
    pub fn fit<const D: usize>(
        model: Model,
        x: &[SVector<f64, D>],
        y: &[SVector<f64, D>],
    ) -> Result<Self> {
        let rms = |m: &dyn SpatialMapping<D>| {
            let r = m.residuals(x, y);
            (r.iter().map(|v| v * v).sum::<f64>() / r.len().max(1) as f64).sqrt()
        };
        let (a, t, scale, fitted_rms, bending) = match model {
            Model::Rigid | Model::Similarity => {
                let s = if model == Model::Rigid {
                    rigid(x, y)?
                } else {
                    similarity(x, y)?
                };
                (
                    s.rotation * s.scale,
                    s.translation,
                    Some(s.scale),
                    rms(&s),
                    None,
                )
            }
            Model::Affine => {
                let f = affine(x, y)?;
                (f.matrix, f.translation, None, rms(&f), None)
            }
            Model::Tps(p) => {
                let spline = ThinPlateSpline::fit(x, y, p)?;
                let (a, t) = spline.affine_part();
                let moved: Vec<f64> = x
                    .iter()
                    .map(|v| (spline.map(v) - (a * v + t)).norm_squared())
                    .collect();
                let bending = (moved.iter().sum::<f64>() / moved.len().max(1) as f64).sqrt();
                (a, t, None, rms(&spline), Some(bending))
            }
        };
        Ok(FittedTransform {
            model: model.name(),
            matrix_4x4: homogeneous(&a, &t),
            scale,
            rms_on_fitted_pairs_m: fitted_rms,
            bending_rms_m: bending,
        })
    }
}

/// `[[A, t], [0, 1]]` in 4 x 4, a 2-D map in its x-y block.
fn homogeneous<const D: usize>(a: &SMatrix<f64, D, D>, t: &SVector<f64, D>) -> [[f64; 4]; 4] {
    let mut m = [[0.0; 4]; 4];
    for (i, row) in m.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    for r in 0..D.min(3) {
        for c in 0..D.min(3) {
            m[r][c] = a[(r, c)];
        }
        m[r][3] = t[r];
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Rotation3, Vector2, Vector3};

    /// A known 3-D similarity comes back as its 4 x 4 matrix, exactly for noiseless pairs;
    /// the affine fit gives the same matrix and the spline's affine part too, with no bending.
    #[test]
    fn a_known_similarity_comes_back_as_its_matrix() {
        let r = Rotation3::from_euler_angles(0.1, -0.2, 0.3);
        let t = Vector3::new(0.5, -1.0, 2.0);
        let x: Vec<Vector3<f64>> = (0..20)
            .map(|i| {
                let f = i as f64;
                Vector3::new(f.sin() * 2.0, (f * 0.7).cos(), 0.1 * f - 1.0)
            })
            .collect();
        let y: Vec<Vector3<f64>> = x.iter().map(|v| r * v * 1.05 + t).collect();
        for model in [Model::Similarity, Model::Affine, Model::Tps(1.0)] {
            let f = FittedTransform::fit(model, &x, &y).unwrap();
            for i in 0..3 {
                for j in 0..3 {
                    assert!(
                        (f.matrix_4x4[i][j] - 1.05 * r[(i, j)]).abs() < 1e-6,
                        "{f:?}"
                    );
                }
                assert!((f.matrix_4x4[i][3] - t[i]).abs() < 1e-6, "{f:?}");
            }
            assert_eq!(f.matrix_4x4[3], [0.0, 0.0, 0.0, 1.0]);
            assert!(f.rms_on_fitted_pairs_m < 1e-6, "{f:?}");
            assert!(f.bending_rms_m.is_none_or(|b| b < 1e-6), "{f:?}");
        }
        let s = FittedTransform::fit(Model::Similarity, &x, &y).unwrap();
        assert!((s.scale.unwrap() - 1.05).abs() < 1e-9);
    }

    /// 2-D pairs fill the x-y block; z passes through. A spline fitted on a bent map bends.
    #[test]
    fn two_dimensional_maps_fill_the_xy_block() {
        let x: Vec<Vector2<f64>> = (0..40)
            .map(|i| Vector2::new((i % 8) as f64 * 0.3, (i / 8) as f64 * 0.4))
            .collect();
        let y: Vec<Vector2<f64>> = x
            .iter()
            .map(|v| Vector2::new(v.x + 0.2, v.y - 0.1 + 0.05 * (3.0 * v.x).sin()))
            .collect();
        let f = FittedTransform::fit(Model::Affine, &x, &y).unwrap();
        assert_eq!(f.matrix_4x4[2], [0.0, 0.0, 1.0, 0.0]);
        assert!((f.matrix_4x4[0][3] - 0.2).abs() < 0.05, "{f:?}");
        let spline = FittedTransform::fit(Model::Tps(0.99), &x, &y).unwrap();
        assert!(spline.bending_rms_m.unwrap() > 0.01, "{spline:?}");
        assert!(spline.rms_on_fitted_pairs_m < f.rms_on_fitted_pairs_m);
        assert!(FittedTransform::fit(Model::Tps(1.5), &x, &y).is_err());
    }
}
