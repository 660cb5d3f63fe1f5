//! Tests of `fusemap_radar_imager::bicubic` (src/bicubic.rs).

use fusemap_radar_imager::bicubic::*;

#[test]
fn a_sampled_paraboloid_peaks_between_samples() {
    let (rows, cols) = (8, 8);
    let f: Vec<f32> = (0..rows * cols)
        .map(|n| {
            let (r, c) = ((n / cols) as f64, (n % cols) as f64);
            (10.0 - (r - 3.3).powi(2) - 0.5 * (c - 4.6).powi(2)) as f32
        })
        .collect();
    let (r, c) = refine_peak(&f, rows, cols, 3, 5);
    assert!((r - 3.3).abs() < 0.02 && (c - 4.6).abs() < 0.02, "{r} {c}");
}
