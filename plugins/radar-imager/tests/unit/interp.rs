//! Tests of `fusemap_radar_imager::interp` (src/interp.rs).

use fusemap_radar_imager::interp::*;
use num_complex::Complex32;

#[test]
fn kernels_reproduce_smooth_data() {
    let line: Vec<Complex32> = (0..10)
        .map(|i| Complex32::new((i * i) as f32, -(i as f32)))
        .collect();
    let v = cubic(&line, 4.5).unwrap();
    assert!(
        (v.re - 20.25).abs() < 1e-4 && (v.im + 4.5).abs() < 1e-5,
        "{v}"
    );
    assert!(cubic(&line, 9.5).is_none() && cubic(&line, -0.1).is_none());
    let dims = [3, 2, 2];
    let data: Vec<Complex32> = (0..12)
        .map(|n| {
            let (i, j, k) = (n % 3, (n / 3) % 2, n / 6);
            Complex32::new((i + 10 * j + 100 * k) as f32, 0.0)
        })
        .collect();
    let v = trilinear(|i| data[i], dims, [1.5, 0.25, 0.5], [false; 3]);
    assert!((v.re - (1.5 + 2.5 + 50.0)).abs() < 1e-4, "{v}");
    assert_eq!(
        trilinear(|i| data[i], dims, [5.0, 0.0, 0.0], [false; 3]).re,
        0.0
    );
    let v = trilinear(|i| data[i], dims, [0.0, 1.5, 0.0], [false, true, false]);
    assert!((v.re - 5.0).abs() < 1e-4, "{v}");
}
