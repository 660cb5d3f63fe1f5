//! What a scattering curve says about its material (seed 002, section 7.1 and Fig. 18): how
//! strong the return is at normal incidence, and how fast it falls as the incidence grows.
//! Smooth surfaces (metal, glass) reflect in a narrow lobe, so their curves start high and
//! fall fast; rough ones (cement) start lower and fall slowly.

use super::curve_library::LibraryCurve;
use serde::Serialize;

/// The level and fall-off of one material's curve.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CurveShape {
    pub material: String,
    /// The first bin's value (the bin that starts at 0 degrees), dB; `None` when it holds too
    /// few samples.
    pub normal_incidence_db: Option<f64>,
    /// The least-squares slope of the dB values against the bin centres, over the non-empty
    /// bins that end at or below the limit, dB per 10 degrees (negative: the curve falls);
    /// `None` with fewer than 3 such bins.
    pub falloff_db_per_10deg: Option<f64>,
    /// The bins the slope is fitted over.
    pub bins: usize,
}

/// The shape of `curve` over the bins that end at or below `max_incidence` (radians).
pub fn curve_shape(curve: &LibraryCurve, max_incidence: f64) -> CurveShape {
    let starts_at_zero = curve.bin_edges_rad.first().is_some_and(|&e| e == 0.0);
    let points: Vec<(f64, f64)> = curve
        .bins_up_to(max_incidence)
        .filter_map(|(w, v)| Some((0.5 * (w[0] + w[1]).to_degrees(), v?)))
        .collect();
    let n = points.len() as f64;
    let slope = (points.len() >= 3).then(|| {
        let mx = points.iter().map(|p| p.0).sum::<f64>() / n;
        let my = points.iter().map(|p| p.1).sum::<f64>() / n;
        let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
        let sxx: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
        10.0 * sxy / sxx
    });
    CurveShape {
        material: curve.name.clone(),
        normal_incidence_db: curve
            .intensity_db
            .first()
            .copied()
            .flatten()
            .filter(|_| starts_at_zero),
        falloff_db_per_10deg: slope,
        bins: points.len(),
    }
}
