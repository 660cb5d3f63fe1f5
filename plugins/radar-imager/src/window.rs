//! Tapers applied along fast time (range) or across channels before an FFT.

use fusemap_core::{CoreError, Result};
use serde::{Deserialize, Serialize};

/// A window: none (rectangular), Hann, or Taylor (4 nearly constant sidelobes at -35 dB).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Window {
    None,
    #[default]
    Hann,
    Taylor,
}

impl Window {
    /// Parses `none`, `hann` or `taylor`.
    pub fn parse(name: &str) -> Result<Self> {
        match name {
            "none" | "rect" => Ok(Window::None),
            "hann" => Ok(Window::Hann),
            "taylor" => Ok(Window::Taylor),
            other => Err(CoreError::invalid(
                "window",
                format!("unknown window {other:?} (none, hann, taylor)"),
            )),
        }
    }

    /// The `n` coefficients, peak 1: [`Window::at`] at the sample centres `(i + 0.5) / n`.
    pub fn coefficients(self, n: usize) -> Vec<f32> {
        let w: Vec<f64> = (0..n)
            .map(|i| self.at((i as f64 + 0.5) / n as f64))
            .collect();
        let peak = w.iter().cloned().fold(f64::MIN, f64::max).max(1e-12);
        w.iter().map(|v| (v / peak) as f32).collect()
    }

    /// The window's shape at `t` in `[0, 1]` across the span (1 in the middle for Hann and
    /// none, about 1 for Taylor).
    ///
    /// Hann: `0.5 (1 - cos(2 pi t))`. Taylor with `nbar = 4`, `SLL = -35 dB`:
    /// `1 + 2 sum_m F_m cos(2 pi m (t - 1/2))` with the usual coefficients `F_m` from
    /// `A = acosh(10^(-SLL/20)) / pi` and `sigma^2 = nbar^2 / (A^2 + (nbar - 1/2)^2)`.
    pub fn at(self, t: f64) -> f64 {
        match self {
            Window::None => 1.0,
            Window::Hann => 0.5 * (1.0 - (std::f64::consts::TAU * t).cos()),
            Window::Taylor => {
                let (nbar, sll) = (4usize, 35.0f64);
                let a = (10f64.powf(sll / 20.0)).acosh() / std::f64::consts::PI;
                let s2 = (nbar * nbar) as f64 / (a * a + (nbar as f64 - 0.5).powi(2));
                let f = |m: usize| {
                    let m2 = (m * m) as f64;
                    let num: f64 = (1..nbar)
                        .map(|i| 1.0 - m2 / s2 / (a * a + (i as f64 - 0.5).powi(2)))
                        .product();
                    let den: f64 = (1..nbar)
                        .filter(|&i| i != m)
                        .map(|i| 1.0 - m2 / (i * i) as f64)
                        .product();
                    let sign = if m % 2 == 1 { 1.0 } else { -1.0 };
                    sign * num / (2.0 * den)
                };
                1.0 + 2.0
                    * (1..nbar)
                        .map(|m| f(m) * (std::f64::consts::TAU * m as f64 * (t - 0.5)).cos())
                        .sum::<f64>()
            }
        }
    }
}
