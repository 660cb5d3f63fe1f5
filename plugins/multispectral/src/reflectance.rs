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
