//! Tests of `fusemap_core::labelled_map::scattering` (src/labelled_map/scattering.rs).

use fusemap_core::labelled_map::*;

#[test]
fn samples_are_averaged_per_bin() {
    let c = ScatteringCurve::from_samples(
        2,
        vec![0.0, 0.5, 1.0],
        [
            (0.1, 2.0),
            (0.2, 4.0),
            (0.7, 1.0),
            (2.0, 9.0),
            (f64::NAN, 1.0),
        ],
    )
    .unwrap();
    assert_eq!(c.count, [2, 1]);
    assert_eq!(c.mean_intensity, [3.0, 1.0]);
    assert!(ScatteringCurve::from_samples(2, vec![0.5, 0.5], []).is_err());
}

#[test]
fn empty_bins_survive_json() {
    let c = ScatteringCurve::from_samples(1, vec![0.0, 0.5, 1.0], [(0.1, 2.0)]).unwrap();
    let text = serde_json::to_string(&c).unwrap();
    let back: ScatteringCurve = serde_json::from_str(&text).unwrap();
    assert!(back.mean_intensity[1].is_nan() && back.count == c.count);
}
