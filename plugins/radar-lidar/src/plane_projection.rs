//! Workspace coordinates from 3-D marker points (seed 000 eqs 9-17): centre the ground markers
//! `p_i` on their mean, take the SVD `P = U S V^T` of the stacked markers (making `V` a
//! rotation, as seed 000 does when `det V = -1`, with the normal turned toward the measuring
//! camera so the plane's 2-D frame is right-handed seen from it), and express points in the
//! plane's frame,
//! `x_hat = V^T (x - p_bar)`; the first two coordinates are the point's place in the plane
//! (the third, its height above it, is dropped).

use fusemap_core::{CoreError, Result};
use nalgebra::{Matrix3, Vector2, Vector3};

/// The best-fitting plane of a set of ground markers, as a frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneFrame {
    /// The markers' mean.
    pub centre: Vector3<f64>,
    /// Columns: the plane's two in-plane axes (largest spread first) and its normal.
    pub axes: Matrix3<f64>,
}

impl PlaneFrame {
    /// The plane through `ground` (at least 3 finite points not on one line).
    pub fn fit(ground: &[Vector3<f64>]) -> Result<Self> {
        const WHAT: &str = "ground plane";
        if ground.len() < 3 {
            return Err(CoreError::invalid(
                WHAT,
                format!("{} markers, at least 3 needed", ground.len()),
            ));
        }
        if ground.iter().any(|p| p.iter().any(|v| !v.is_finite())) {
            return Err(CoreError::invalid(WHAT, "a coordinate is not finite"));
        }
        let centre = ground.iter().sum::<Vector3<f64>>() / ground.len() as f64;
        // V of P = U S V^T is the eigenvector basis of P^T P, singular values descending.
        let m = ground.iter().fold(Matrix3::zeros(), |acc, p| {
            let d = p - centre;
            acc + d * d.transpose()
        });
        let svd = m.svd(false, true);
        let v_t = svd
            .v_t
            .ok_or_else(|| CoreError::invalid(WHAT, "the SVD failed"))?;
        let mut order = [0, 1, 2];
        order.sort_by(|&a, &b| svd.singular_values[b].total_cmp(&svd.singular_values[a]));
        if svd.singular_values[order[1]] <= 1e-12 * svd.singular_values[order[0]] {
            return Err(CoreError::invalid(WHAT, "the markers lie on one line"));
        }
        let mut axes = Matrix3::from_columns(&order.map(|k| v_t.row(k).transpose()));
        // The normal's sign is the SVD's choice: turn it toward the origin of the points'
        // frame (the camera that measured them), then make the frame a rotation by the
        // second axis, so that the plane's coordinates are right-handed seen from the
        // camera's side, as a radar's (x forward, y left, z up) are seen from above.
        if axes.column(2).dot(&centre) > 0.0 {
            axes.set_column(2, &-axes.column(2));
        }
        if axes.determinant() < 0.0 {
            axes.set_column(1, &-axes.column(1));
        }
        Ok(PlaneFrame { centre, axes })
    }

    /// `x` in the plane's frame: in-plane coordinates and height.
    pub fn standardise(&self, x: &Vector3<f64>) -> Vector3<f64> {
        self.axes.transpose() * (x - self.centre)
    }

    /// `x` projected into the plane, in its 2-D coordinates (eq 17).
    pub fn project(&self, x: &Vector3<f64>) -> Vector2<f64> {
        self.standardise(x).xy()
    }
}
