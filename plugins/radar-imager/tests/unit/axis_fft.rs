//! Tests of `fusemap_radar_imager::axis_fft` (src/axis_fft.rs).

use fusemap_radar_imager::axis_fft::*;
use num_complex::Complex32;

#[test]
fn the_two_axis_inverse_is_the_direct_sum() {
    let dims = [12, 3, 10];
    let data: Vec<Complex32> = (0..360)
        .map(|i| Complex32::new((i as f32 * 0.37).sin(), (i as f32 * 0.11).cos()))
        .collect();
    let at = |i0: usize, i1: usize, i2: usize| data[(i0 * 3 + i1) * 10 + i2];
    // Sample m of the last axis is frequency m - 5 of a 16-sample period: the sum over
    // (q0, m) of x exp(+j 2 pi (q0 i0 / 12 + (m - 5) i2 / 16)), directly.
    let want = |i0: usize, i1: usize, i2: usize| -> Complex32 {
        let mut sum = Complex32::new(0.0, 0.0);
        for q0 in 0..12 {
            for q2 in 0..10 {
                let t = (q0 * i0) as f32 / 12.0 + (q2 as f32 - 5.0) * i2 as f32 / 16.0;
                sum += at(q0, i1, q2) * Complex32::from_polar(1.0, std::f32::consts::TAU * t);
            }
        }
        sum
    };
    // The last axis kept from sample 3 to 7.
    let got = inverse_first_and_last(data.clone(), dims, 16, 3..8);
    assert_eq!(got.len(), 12 * 3 * 5);
    for i0 in 0..12 {
        for i1 in 0..3 {
            for i2 in 3..8 {
                let w = want(i0, i1, i2);
                let g = got[(i0 * 3 + i1) * 5 + i2 - 3];
                assert!((w - g).norm() < 1e-4, "({i0}, {i1}, {i2}): {g} vs {w}");
            }
        }
    }
}

#[test]
fn band_limited_padding_interpolates_a_tone() {
    // A tone along axis 1, sampled 8 times; forward with 16 outputs then inverse gives the
    // tone at twice the rate.
    let n = 8;
    let tone = |x: f64| {
        let p = std::f64::consts::TAU * 1.0 * x / n as f64;
        Complex32::new(p.cos() as f32, p.sin() as f32)
    };
    let data: Vec<Complex32> = (0..2 * n).map(|i| tone((i % n) as f64)).collect();
    let (f, d) = transform_axis(&data, [2, n, 1], 1, n, 16);
    assert_eq!(d, [2, 16, 1]);
    // The inverse of the 16 outputs, directly: the tone at twice the rate.
    for q in 0..16 {
        let t: Complex32 = (0..16)
            .map(|b| {
                let turns = (signed(b, 16) * q as isize) as f32 / 16.0;
                f[16 + b] * Complex32::from_polar(1.0, std::f32::consts::TAU * turns)
            })
            .sum();
        let want = tone(q as f64 / 2.0) * n as f32;
        assert!((t - want).norm() < 1e-3, "{q}: {t} vs {want}");
    }
}
