//! Per-material scattering curves (seed 002, section 7.1 and Fig. 18): the radar samples of
//! the map points inside a material's labelled area (see
//! [`crate::assembly::material_interior`]), from every radar position, averaged per
//! incidence-angle bin. A curve's value is the mean linear power (the radar layer's units);
//! its count says how many samples each bin holds.

use super::radar_layer::Sample;
use crate::Result;
use fusemap_core::ScatteringCurve;
use std::collections::BTreeMap;

/// Bin edges from 0 to 90 degrees in steps of `bin_deg`, radians.
pub fn bin_edges(bin_deg: f64) -> Vec<f64> {
    let n = (90.0 / bin_deg.clamp(0.1, 90.0)).round().max(1.0) as usize;
    (0..=n)
        .map(|k| (k as f64 * 90.0 / n as f64).to_radians())
        .collect()
}

/// One curve per material that has samples at points marked `interior` (material 0, unknown,
/// left out), in id order.
pub fn scattering_curves(
    samples: &[Sample],
    material: &[u16],
    interior: &[bool],
    bin_deg: f64,
) -> Result<Vec<ScatteringCurve>> {
    let mut by_material: BTreeMap<u16, Vec<(f64, f64)>> = BTreeMap::new();
    for s in samples {
        let m = material[s.point];
        if m != 0 && interior[s.point] {
            by_material
                .entry(m)
                .or_default()
                .push((s.incidence, s.intensity));
        }
    }
    by_material
        .into_iter()
        .map(|(m, v)| Ok(ScatteringCurve::from_samples(m, bin_edges(bin_deg), v)?))
        .collect()
}
