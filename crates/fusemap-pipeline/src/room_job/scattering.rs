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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn samples_average_per_material_and_bin() {
        let s = |point, deg: f64, intensity| Sample {
            point,
            incidence: deg.to_radians(),
            intensity,
        };
        let samples = [
            s(0, 2.0, 1.0),
            s(1, 4.0, 3.0),
            s(2, 40.0, 5.0),
            s(3, 1.0, 9.0),
            s(4, 3.0, 100.0),
        ];
        let interior = [true, true, true, true, false];
        let curves = scattering_curves(&samples, &[4, 4, 4, 0, 4], &interior, 10.0).unwrap();
        assert_eq!(curves.len(), 1);
        let c = &curves[0];
        assert_eq!((c.material, c.count[0], c.count[4]), (4, 2, 1));
        assert_eq!((c.mean_intensity[0], c.mean_intensity[4]), (2.0, 5.0));
        assert!(c.mean_intensity[1].is_nan());
        assert_eq!(bin_edges(5.0).len(), 19);
    }
}
