//! Radar scattering of a material against incidence angle.

use crate::{CoreError, Result};
use serde::{Deserialize, Serialize};

/// Mean linear radar intensity per incidence-angle bin for one material.
///
/// Bin `k` covers `[bin_edges_rad[k], bin_edges_rad[k + 1])`; a bin without samples has a NaN
/// mean (stored as `null` in JSON) and count 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScatteringCurve {
    pub material: u16,
    pub bin_edges_rad: Vec<f64>,
    #[serde(with = "nan_as_null")]
    pub mean_intensity: Vec<f64>,
    pub count: Vec<u64>,
}

impl ScatteringCurve {
    /// Averages `(incidence, intensity)` samples into the bins; samples outside the edges or
    /// with non-finite values are skipped. Edges must be finite and strictly increasing.
    pub fn from_samples(
        material: u16,
        bin_edges_rad: Vec<f64>,
        samples: impl IntoIterator<Item = (f64, f64)>,
    ) -> Result<Self> {
        let bins = bin_edges_rad.len().saturating_sub(1);
        let mut sum = vec![0.0; bins];
        let mut count = vec![0u64; bins];
        let mut curve = ScatteringCurve {
            material,
            bin_edges_rad,
            mean_intensity: Vec::new(),
            count: Vec::new(),
        };
        curve.check_edges("scattering curve")?;
        for (angle, value) in samples {
            if !(angle.is_finite() && value.is_finite()) {
                continue;
            }
            let k = curve.bin_edges_rad.partition_point(|&e| e <= angle);
            if k == 0 || k > bins {
                continue;
            }
            sum[k - 1] += value;
            count[k - 1] += 1;
        }
        curve.mean_intensity = sum
            .iter()
            .zip(&count)
            .map(|(&s, &c)| if c == 0 { f64::NAN } else { s / c as f64 })
            .collect();
        curve.count = count;
        Ok(curve)
    }

    fn check_edges(&self, source: &str) -> Result<()> {
        let e = &self.bin_edges_rad;
        if e.len() < 2 || e.iter().any(|v| !v.is_finite()) || e.windows(2).any(|w| w[1] <= w[0]) {
            return Err(CoreError::invalid(
                source,
                "scattering bin edges must be at least two finite, strictly increasing angles",
            ));
        }
        Ok(())
    }

    /// Checks the edges and that means and counts have one value per bin.
    pub fn validate(&self, source: &str) -> Result<()> {
        self.check_edges(source)?;
        let bins = self.bin_edges_rad.len() - 1;
        if self.mean_intensity.len() != bins || self.count.len() != bins {
            return Err(CoreError::length(
                format!("{source}: scattering curve of material {}", self.material),
                self.mean_intensity.len().min(self.count.len()),
                bins,
            ));
        }
        Ok(())
    }
}

mod nan_as_null {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(v: &[f64], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(v.iter().map(|x| x.is_finite().then_some(*x)))
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
        let v: Vec<Option<f64>> = Vec::deserialize(d)?;
        Ok(v.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect())
    }
}
