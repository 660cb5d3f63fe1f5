//! Tests of `fusemap_radar_imager::fastmath` (src/fastmath.rs).

#[test]
fn matches_the_library_functions() {
    for i in -2000..2000 {
        let t = i as f32 * 0.001_37 + 123.0;
        let wrapped = fusemap_radar_imager::fastmath::wrap_turns(f64::from(t));
        let off = (wrapped - f64::from(t).fract()).rem_euclid(1.0);
        assert!(wrapped.abs() <= 0.5 && off.min(1.0 - off) < 1e-12);
        let (s, c) = fusemap_radar_imager::fastmath::sincos_turns(t);
        let x = std::f64::consts::TAU * (t as f64);
        assert!((s as f64 - x.sin()).abs() < 4e-6 && (c as f64 - x.cos()).abs() < 4e-6);
    }
}
