//! Tests of `fusemap_radar_imager::monostatic` (src/monostatic.rs).

use fusemap_radar_imager::monostatic::*;

#[test]
fn regular_axes_are_found_and_irregular_ones_refused() {
    let v: Vec<f64> = (0..10)
        .flat_map(|i| [i as f64 * 0.002, i as f64 * 0.002])
        .collect();
    let (a, d, n) = regular_axis(&v, 1e-4).unwrap();
    assert_eq!((n, a), (10, 0.0));
    assert!((d - 0.002).abs() < 1e-12);
    assert!(regular_axis(&[0.0, 0.002, 0.0035], 1e-4).is_none());
    assert_eq!(regular_axis(&[0.1, 0.1], 1e-4), Some((0.1, 0.0, 1)));
}
