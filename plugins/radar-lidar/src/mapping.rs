//! The spatial mappings from radar estimates to true positions, and fitting one by name: the
//! properly nested models of seed 000 (similarity within affine within thin-plate spline),
//! with the rigid fit below them for sensors whose scale is known.

use crate::affine::affine;
use crate::procrustes::{rigid, similarity};
use crate::tps::ThinPlateSpline;
use fusemap_core::Result;
use nalgebra::SVector;
use serde::{Deserialize, Serialize};

/// A fitted map of `D`-dimensional points.
pub trait SpatialMapping<const D: usize>: Send + Sync {
    /// Where `x` maps to.
    fn map(&self, x: &SVector<f64, D>) -> SVector<f64, D>;

    /// `|map(x_i) - y_i|` for each pair.
    fn residuals(&self, x: &[SVector<f64, D>], y: &[SVector<f64, D>]) -> Vec<f64> {
        x.iter()
            .zip(y)
            .map(|(a, b)| (self.map(a) - b).norm())
            .collect()
    }
}

/// Which mapping to fit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Model {
    Rigid,
    Similarity,
    Affine,
    /// Thin-plate spline with data weight `p` in `[0, 1]` (seed 000 eq 29).
    Tps(f64),
}

impl Model {
    /// The model's name as the CLI and the metrics write it.
    pub fn name(&self) -> &'static str {
        match self {
            Model::Rigid => "rigid",
            Model::Similarity => "similarity",
            Model::Affine => "affine",
            Model::Tps(_) => "tps",
        }
    }

    /// Fits the model taking `x` onto `y`.
    pub fn fit<const D: usize>(
        &self,
        x: &[SVector<f64, D>],
        y: &[SVector<f64, D>],
    ) -> Result<Box<dyn SpatialMapping<D>>> {
        Ok(match *self {
            Model::Rigid => Box::new(rigid(x, y)?),
            Model::Similarity => Box::new(similarity(x, y)?),
            Model::Affine => Box::new(affine(x, y)?),
            Model::Tps(p) => Box::new(ThinPlateSpline::fit(x, y, p)?),
        })
    }
}
