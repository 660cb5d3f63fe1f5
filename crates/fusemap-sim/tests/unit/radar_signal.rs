//! Tests of `fusemap_sim::radar::signal` (src/radar/signal.rs).

use crate::spectrum::dft;
use fusemap_core::radar::{ChirpConfig, SPEED_OF_LIGHT};
use fusemap_sim::radar::signal::*;
use nalgebra::Point3;
use num_complex::Complex32;
use rand::Rng;

fn chirp() -> ChirpConfig {
    seed001_chirp()
}

/// The fraction is `rem_euclid(1.0)` to the bit (the committed datasets depend on it): on
/// values of every magnitude an echo's cycle count takes (1e-3 to 1e12), both signs,
/// whole numbers and signed zeros.
#[test]
fn the_fraction_is_rem_euclid_to_the_bit() {
    use rand::SeedableRng;
    let mut rng = rand::rngs::StdRng::seed_from_u64(5);
    let mut values = vec![0.0, -0.0, 1.0, -1.0, -3.0, 2.5, -2.5, 1e-300, -1e-300];
    for _ in 0..200_000 {
        let magnitude = 10f64.powf(rng.gen_range(-3.0..12.0));
        let sign = if rng.gen_bool(0.5) { -1.0 } else { 1.0 };
        values.push(sign * magnitude * rng.gen_range(1.0..10.0));
        values.push((sign * magnitude).round());
    }
    for x in values {
        assert_eq!(fraction(x).to_bits(), x.rem_euclid(1.0).to_bits(), "{x:e}");
    }
}

#[test]
fn a_point_target_peaks_at_the_predicted_range_bin() {
    let c = chirp();
    let p = Point3::new(1.234, 0.05, 0.0);
    let (tx, rx) = (Point3::new(0.0, 0.0, 0.0), Point3::new(0.0, -0.005, 0.0));
    let mut s = vec![Complex32::new(0.0, 0.0); c.samples];
    add_pair(
        &c,
        &tx,
        &rx,
        &[Echo {
            position: p,
            strength: 1000.0,
            phase: 0.0,
        }],
        1.0,
        0.0,
        0.0,
        0.0,
        &mut s,
    );
    let peak = dft(&s)
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.norm().total_cmp(&b.1.norm()))
        .map(|(i, _)| i)
        .unwrap_or(0);
    // f_IF = S tau, bin = f_IF N / fs; tau from the exact bistatic path.
    let tau = ((p - tx).norm() + (rx - p).norm()) / SPEED_OF_LIGHT;
    let bin = c.slope_hz_per_s * tau * c.samples as f64 / c.sample_rate_hz;
    assert!(
        (peak as f64 - bin).abs() <= 0.5,
        "peak {peak}, predicted {bin}"
    );
}

#[test]
fn the_phase_across_channels_follows_the_path_difference() {
    let c = chirp();
    let p = Point3::new(2.0, 0.7, 0.1);
    let rx = Point3::new(0.0, 0.0, 0.0);
    let phase_of = |tx: Point3<f64>| {
        let mut s = vec![Complex32::new(0.0, 0.0); c.samples];
        add_pair(
            &c,
            &tx,
            &rx,
            &[Echo {
                position: p,
                strength: 1000.0,
                phase: 0.3,
            }],
            1.0,
            0.0,
            0.0,
            0.0,
            &mut s,
        );
        s[0].arg() as f64
    };
    let (a, b) = (Point3::new(0.0, 0.0, 0.0), Point3::new(0.0, 0.0025, 0.0));
    // At the first sample the phase difference is 2 pi (f0 + S t0) d tau, less the small
    // quadratic term.
    let dt = ((p - b).norm() - (p - a).norm()) / SPEED_OF_LIGHT;
    let (ta, tb) = (
        ((p - a).norm() + (rx - p).norm()) / SPEED_OF_LIGHT,
        ((p - b).norm() + (rx - p).norm()) / SPEED_OF_LIGHT,
    );
    let want = std::f64::consts::TAU
        * ((c.start_frequency_hz + c.slope_hz_per_s * c.adc_start_time_s) * dt
            - 0.5 * c.slope_hz_per_s * (tb * tb - ta * ta));
    let got = phase_of(b) - phase_of(a);
    let wrap = |x: f64| {
        (x + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
    };
    assert!(wrap(got - want).abs() < 1e-4, "{got} vs {want}");
}
