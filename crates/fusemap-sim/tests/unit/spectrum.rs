//! The discrete Fourier transform the radar tests read their echoes' spectra with.

use num_complex::Complex32;

/// `X_k = sum_n x_n exp(-2 pi i k n / N)`, the unnormalised forward transform, summed directly
/// in f64 (the tests transform a few hundred samples; a planned FFT would be compiled into the
/// test binary for nothing).
pub fn dft(x: &[Complex32]) -> Vec<Complex32> {
    let n = x.len();
    (0..n)
        .map(|k| {
            let (mut re, mut im) = (0.0f64, 0.0f64);
            for (j, v) in x.iter().enumerate() {
                let angle = -std::f64::consts::TAU * ((k * j) % n) as f64 / n as f64;
                let (s, c) = angle.sin_cos();
                re += v.re as f64 * c - v.im as f64 * s;
                im += v.re as f64 * s + v.im as f64 * c;
            }
            Complex32::new(re as f32, im as f32)
        })
        .collect()
}
