//! Tests of `fusemap_radar_imager::rma` (src/rma.rs).

use fusemap_radar_imager::interp::cubic;
use fusemap_radar_imager::rma::*;
use num_complex::Complex32;

/// The step kept along the sweep holds the gate's fastest tone under [`MAX_LINE_STEP`] per
/// kept sample, where cubic interpolation of it errs by under 0.4 %; at least four
/// samples remain.
#[test]
fn kept_wavenumbers_interpolate_the_gated_lines() {
    let dk = 0.326;
    for half_gate in [0.05, 0.19, 0.44] {
        let step = line_step(256, dk, half_gate);
        let turn = 2.0 * half_gate * dk * step as f64;
        assert!(turn <= MAX_LINE_STEP, "{half_gate}: step {step}");
        assert!(256usize.div_ceil(step) >= 4);
        let tone: Vec<Complex32> = (0..32)
            .map(|i| Complex32::from_polar(1.0, (turn * i as f64) as f32))
            .collect();
        for f in 0..50 {
            let t = 10.0 + f as f32 / 50.0;
            let want = Complex32::from_polar(1.0, (turn * f64::from(t)) as f32);
            let got = cubic(&tone, t).unwrap();
            assert!((got - want).norm() < 0.004, "{half_gate} at {t}: {got}");
        }
    }
    assert_eq!(line_step(256, dk, 0.44), 2, "seed 001's benchmark gate");
    assert_eq!(line_step(8, dk, 0.001), 2, "four samples of eight kept");
    assert_eq!(line_step(256, dk, 2.0), 1, "a gate too wide to thin");
}
