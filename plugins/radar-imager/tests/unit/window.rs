//! Tests of `fusemap_radar_imager::window` (src/window.rs).

use fusemap_radar_imager::window::*;

#[test]
fn windows_are_symmetric_and_taper() {
    for w in [Window::Hann, Window::Taylor] {
        let c = w.coefficients(64);
        assert!((c[0] - c[63]).abs() < 1e-6 && (c[10] - c[53]).abs() < 1e-6);
        assert!(c[0] < 0.5 && (c[31] - 1.0).abs() < 0.01, "{w:?} {c:?}");
    }
    assert!(Window::None.coefficients(8).iter().all(|&v| v == 1.0));
    assert!(Window::parse("kaiser").is_err());
}
