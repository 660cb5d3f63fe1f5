//! Tests of `fusemap_multispectral::reflectance` (src/reflectance.rs).

use fusemap_core::image::Image;
use fusemap_core::image::PixelData;
use fusemap_multispectral::reflectance::*;

fn frame(w: usize, h: usize, f: impl Fn(usize, usize) -> u16) -> Image {
    let data = (0..w * h).map(|i| f(i % w, i / w)).collect();
    Image::new(w, h, 1, PixelData::U16(data)).unwrap()
}

#[test]
fn noise_free_frames_invert_gain_and_illumination() {
    // Pixel gain g and band illumination e vary; reflectance rho: raw = dark + g e rho.
    let (w, h) = (12, 9);
    let rho = |x: usize, y: usize| 0.05 + 0.07 * ((x * 7 + y * 3) % 13) as f64;
    let ge = |x: usize, y: usize| 20_000.0 + 1_500.0 * ((x + 2 * y) % 9) as f64;
    let dark = frame(w, h, |x, _| 1_000 + x as u16);
    let white = frame(w, h, |x, y| {
        (1_000.0 + x as f64 + ge(x, y) * 0.99).round() as u16
    });
    let raw = frame(w, h, |x, y| {
        (1_000.0 + x as f64 + ge(x, y) * rho(x, y)).round() as u16
    });
    let (m, rep) = calibrate(&raw, &dark, &white, &CalibrationSettings::default()).unwrap();
    assert_eq!((rep.saturated, rep.underexposed), (0, 0));
    for y in 0..h {
        for x in 0..w {
            // DN rounding: half a DN over a span of 20,000 DN.
            let err = (f64::from(m.values[y * w + x]) - rho(x, y)).abs();
            assert!(err < 1e-4, "({x}, {y}): {err}");
        }
    }
}

#[test]
fn saturated_dark_and_mismatched_frames_are_reported() {
    let (w, h) = (4, 3);
    let dark = frame(w, h, |_, _| 1_000);
    let white = frame(w, h, |x, _| if x == 0 { 1_010 } else { 30_000 });
    let raw = frame(w, h, |x, y| if (x, y) == (3, 2) { 65_535 } else { 5_000 });
    let (m, rep) = calibrate(&raw, &dark, &white, &CalibrationSettings::default()).unwrap();
    assert_eq!((rep.saturated, rep.underexposed), (1, 3));
    assert!(m.values[0].is_nan() && m.values[11].is_nan() && m.values[1].is_finite());
    let e = calibrate(&raw, &dark, &dark, &CalibrationSettings::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("not brighter"), "{e}");
    let small = frame(2, 2, |_, _| 0);
    let e = calibrate(&raw, &small, &white, &CalibrationSettings::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("dark reference is 2 x 2"), "{e}");
}
