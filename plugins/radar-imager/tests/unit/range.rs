//! Tests of `fusemap_radar_imager::range` (src/range.rs).

use fusemap_core::radar::ChirpConfig;
use fusemap_radar_imager::range::*;
use fusemap_sim::radar::signal::{Echo, add_pair};
use nalgebra::Point3;
use num_complex::Complex32;

pub fn chirp() -> ChirpConfig {
    fusemap_sim::radar::signal::seed001_chirp()
}

#[test]
fn a_target_peaks_at_its_path_with_the_matched_phase() {
    let c = chirp();
    let rc = RangeCompressor::new(&c, RangeOptions::default()).unwrap();
    let p = Point3::new(1.2345, 0.1, 0.0);
    let (tx, rx) = (Point3::origin(), Point3::new(0.0, 0.002, 0.0));
    let mut s = vec![Complex32::new(0.0, 0.0); c.samples];
    let e = Echo {
        position: p,
        strength: 1000.0,
        phase: 0.4,
    };
    add_pair(&c, &tx, &rx, &[e], 1.0, 0.0, 0.0, 0.0, &mut s);
    let mut out = vec![Complex32::new(0.0, 0.0); rc.bins()];
    rc.compress(&s, &mut out);
    let path = (p - tx).norm() + (p - rx).norm();
    let (peak, _) = out
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.norm().total_cmp(&b.1.norm()))
        .unwrap();
    let want = path / rc.path_per_bin();
    assert!((peak as f64 - want).abs() <= 0.5, "{peak} vs {want}");
    // After removing the matched phase, what is left is the echo's own phase.
    let v = sample_at(&out, want as f32);
    let ph = v.arg() as f64 - std::f64::consts::TAU * rc.phase_turns(path);
    let wrap =
        (ph - 0.4 + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
    assert!(wrap.abs() < 0.05, "residual phase {wrap}");
}
