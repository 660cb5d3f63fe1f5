//! Tests of `fusemap_core::least_squares` (src/least_squares.rs).

use fusemap_core::least_squares::*;
use nalgebra::DMatrix;

/// A line fit `y = a + b x` on x = 0..9 with unit variance: `var(b) = 1 / sum (x - mean)^2`;
/// a column no residual responds to has an infinite deviation.
#[test]
fn a_line_fits_deviations_and_an_unfixed_parameter() {
    let j = DMatrix::from_fn(10, 3, |r, c| match c {
        0 => 1.0,
        1 => r as f64,
        _ => 0.0,
    });
    let sd = deviations(&j, 1.0, 3);
    let sxx: f64 = (0..10).map(|x| (x as f64 - 4.5).powi(2)).sum();
    assert!((sd[1] - (1.0 / sxx).sqrt()).abs() < 1e-12, "{sd:?}");
    assert!(sd[2].is_infinite());
    let two = deviations(&j, 4.0, 2);
    assert_eq!(two.len(), 2);
    assert!((two[1] - 2.0 * (1.0 / sxx).sqrt()).abs() < 1e-12);
}
