//! A taper across a synthetic aperture: one weight per (scan position, TX-RX pair) from where
//! its virtual element `v = pos + (tx + rx) / 2` lies in the aperture.
//!
//! An untapered aperture images a point through a sinc-like response whose first sidelobe is
//! only 13 dB down; next to a strong specular glint (a window or a plate seen square on) those
//! sidelobes bury the weaker returns around it. Weighting the elements by a window across the
//! aperture lowers the sidelobes (Taylor's design: -35 dB) at the cost of a wider main lobe
//! (across a rail, measured in tests/psf.rs: -32.9 dB and 1.35x for Taylor, -30.0 dB and
//! 1.65x for Hann). The aperture's axes are the principal axes of the virtual
//! elements (the eigenvectors of their covariance), so a tilted or irregular aperture is
//! handled as a regular one; along each axis spanning more than 1 mm the element at fraction
//! `t` of the span takes the window's value at `t`, and the weights are the product over axes,
//! scaled to a mean of 1 so that the image's coherent gain stays the number of contributions.

use crate::window::Window;
use nalgebra::{Matrix3, Point3, Vector3};

/// Axes spanning less than this (metres) are not tapered: the aperture is flat across them.
const MIN_SPAN_M: f64 = 1e-3;

/// The weight of each virtual element under `window` (all 1 for [`Window::None`] or fewer
/// than two elements).
pub fn aperture_weights(elements: &[Point3<f64>], window: Window) -> Vec<f32> {
    let n = elements.len();
    if window == Window::None || n < 2 {
        return vec![1.0; n];
    }
    let mean = elements.iter().map(|p| p.coords).sum::<Vector3<f64>>() / n as f64;
    let cov = elements
        .iter()
        .map(|p| (p.coords - mean) * (p.coords - mean).transpose())
        .sum::<Matrix3<f64>>()
        / n as f64;
    let axes = cov.symmetric_eigen().eigenvectors;
    let mut w = vec![1.0f64; n];
    for axis in axes.column_iter() {
        let along: Vec<f64> = elements.iter().map(|p| p.coords.dot(&axis)).collect();
        let (lo, hi) = along
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &a| {
                (lo.min(a), hi.max(a))
            });
        if hi - lo <= MIN_SPAN_M || hi.is_nan() || lo.is_nan() {
            continue;
        }
        for (w, a) in w.iter_mut().zip(&along) {
            *w *= window.at((a - lo) / (hi - lo));
        }
    }
    let total: f64 = w.iter().sum();
    if total.is_nan() || total <= 0.0 {
        return vec![1.0; n];
    }
    w.iter().map(|v| (v * n as f64 / total) as f32).collect()
}
