//! Gaussian noise sources of the sensor models.

use rand_distr::Normal;

/// Zero-mean Gaussian with standard deviation `sd`; a negative or non-finite `sd` (which scene
/// checks refuse) gives no noise rather than an error mid-render.
pub fn gaussian(sd: f64) -> Normal<f64> {
    let sd = if sd.is_finite() && sd > 0.0 { sd } else { 0.0 };
    Normal::new(0.0, sd).expect("a finite, non-negative standard deviation is valid")
}
