//! Reflectance calibration of a raw mosaic against its dark and white references (seed 002
//! section 4.2): `F_real = (F_raw - F_black) / (F_white - F_black) x rho_white` per pixel, with
//! `rho_white` the white board's reflectance (0.99 for the simulator's board and for common
//! PTFE targets). Pixels whose raw or white value is saturated, or whose white-to-dark span is
//! too small to divide by, are masked (NaN) and counted.

use fusemap_core::image::Image;
use fusemap_core::{CoreError, Result};
use serde::Serialize;

/// Calibration settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CalibrationSettings {
    /// A raw or white value at or above this (DN) is saturated.
    pub saturation_dn: f32,
    /// A white-to-dark span below this (DN) is under-exposed.
    pub min_span_dn: f32,
    /// Reflectance of the white reference.
    pub white_reflectance: f32,
}

impl Default for CalibrationSettings {
    fn default() -> Self {
        CalibrationSettings {
            saturation_dn: 65_000.0,
            min_span_dn: 64.0,
            white_reflectance: 0.99,
        }
    }
}

/// One reflectance value per raw pixel (NaN where masked), row-major.
#[derive(Debug, Clone, PartialEq)]
pub struct ReflectanceMosaic {
    pub width: usize,
    pub height: usize,
    pub values: Vec<f32>,
}

/// How many pixels calibration masked and why.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct ExposureReport {
    pub pixels: usize,
    pub saturated: usize,
    pub underexposed: usize,
}

/// Calibrates `raw` (one channel) against `dark` and `white` of the same size. Fails on a size
/// or channel mismatch, and when the white reference is nowhere brighter than the dark one by
/// the minimum span (a white frame taken with the lens capped, or the two swapped).
pub fn calibrate(
    raw: &Image,
    dark: &Image,
    white: &Image,
    settings: &CalibrationSettings,
) -> Result<(ReflectanceMosaic, ExposureReport)> {
    let (w, h) = (raw.width(), raw.height());
    for (name, img) in [("dark", dark), ("white", white)] {
        if img.width() != w || img.height() != h || img.channels() != 1 || raw.channels() != 1 {
            return Err(CoreError::invalid(
                "reflectance calibration",
                format!(
                    "the {name} reference is {} x {} x {} but the raw mosaic {w} x {h} x {} (one channel each)",
                    img.width(),
                    img.height(),
                    img.channels(),
                    raw.channels()
                ),
            ));
        }
    }
    let value = |img: &Image, x: usize, y: usize| img.get(x, y, 0).unwrap_or(f32::NAN);
    let mut report = ExposureReport {
        pixels: w * h,
        saturated: 0,
        underexposed: 0,
    };
    let mut values = vec![f32::NAN; w * h];
    let mut brightest_span = f32::NEG_INFINITY;
    for y in 0..h {
        for x in 0..w {
            let (r, d, wh) = (value(raw, x, y), value(dark, x, y), value(white, x, y));
            let span = wh - d;
            brightest_span = brightest_span.max(span);
            if r >= settings.saturation_dn || wh >= settings.saturation_dn {
                report.saturated += 1;
            } else if span.is_nan() || span < settings.min_span_dn {
                report.underexposed += 1;
            } else {
                values[y * w + x] = (r - d) / span * settings.white_reflectance;
            }
        }
    }
    if w * h > 0 && (brightest_span.is_nan() || brightest_span < settings.min_span_dn) {
        return Err(CoreError::invalid(
            "reflectance calibration",
            format!(
                "the white reference is not brighter than the dark one (largest white - dark span {brightest_span} DN, {} needed)",
                settings.min_span_dn
            ),
        ));
    }
    Ok((
        ReflectanceMosaic {
            width: w,
            height: h,
            values,
        },
        report,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use fusemap_core::image::PixelData;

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
}
