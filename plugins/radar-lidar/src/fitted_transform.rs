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
