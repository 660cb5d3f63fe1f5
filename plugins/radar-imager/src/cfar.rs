//! Constant-false-alarm-rate peak search on a power array of up to three axes: local maxima
//! that pass a CFAR test (cell averaging or ordered statistic) or a dynamic threshold below the
//! strongest cell, with sub-cell positions.
//!
//! CFAR compares a candidate's power with `alpha` times the noise estimated from the training
//! cells of a cube around it (outside a guard cube): their mean (CA) or their `k`-th smallest
//! (OS, `k = 3/4` of them). For CA with `n` training cells and false-alarm rate `P_fa` on
//! exponentially distributed noise power, `alpha = n (P_fa^(-1/n) - 1)`. Sub-cell positions
//! come from a parabola through the log powers along each axis.

use fusemap_core::{CoreError, Result};

/// How a candidate is accepted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Threshold {
    CellAveraging {
        guard: usize,
        train: usize,
        pfa: f64,
    },
    OrderedStatistic {
        guard: usize,
        train: usize,
        scale_db: f64,
    },
    /// Within this many dB of the strongest cell.
    Dynamic { below_peak_db: f64 },
}

impl Default for Threshold {
    fn default() -> Self {
        Threshold::CellAveraging {
            guard: 2,
            train: 3,
            pfa: 1e-4,
        }
    }
}

/// A detected local maximum.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellPeak {
    pub power: f32,
    /// Fractional index along each axis (first axis fastest in memory).
    pub index: [f64; 3],
}

/// The peaks of `power` (`dims[0]` fastest) that pass `threshold`, strongest first. Fails on
/// a length mismatch or non-finite power.
pub fn find_peaks(power: &[f32], dims: [usize; 3], threshold: Threshold) -> Result<Vec<CellPeak>> {
    let [nx, ny, nz] = dims;
    if power.len() != nx * ny * nz {
        return Err(CoreError::length("power array", power.len(), nx * ny * nz));
    }
    if power.iter().any(|p| !p.is_finite()) {
        return Err(CoreError::invalid("power array", "holds non-finite values"));
    }
    let peak = power.iter().cloned().fold(0.0f32, f32::max);
    let at = |i: isize, j: isize, k: isize| -> Option<f32> {
        (i >= 0 && j >= 0 && k >= 0 && (i as usize) < nx && (j as usize) < ny && (k as usize) < nz)
            .then(|| power[((k as usize) * ny + j as usize) * nx + i as usize])
    };
    let mut found = Vec::new();
    for k in 0..nz as isize {
        for j in 0..ny as isize {
            for i in 0..nx as isize {
                let p = at(i, j, k).unwrap_or(0.0);
                if p <= 0.0
                    || !is_local_max(&at, [i, j, k], p)
                    || !passes(&at, [i, j, k], p, peak, threshold, dims)
                {
                    continue;
                }
                let mut index = [i as f64, j as f64, k as f64];
                for (a, x) in index.iter_mut().enumerate() {
                    let mut o = [0isize; 3];
                    o[a] = 1;
                    let l = at(i - o[0], j - o[1], k - o[2]);
                    let r = at(i + o[0], j + o[1], k + o[2]);
                    *x += parabola_vertex(
                        l.map_or(0.0, f64::from),
                        f64::from(p),
                        r.map_or(0.0, f64::from),
                    );
                }
                found.push(CellPeak { power: p, index });
            }
        }
    }
    found.sort_by(|a, b| b.power.total_cmp(&a.power));
    Ok(found)
}

fn is_local_max(at: &impl Fn(isize, isize, isize) -> Option<f32>, c: [isize; 3], p: f32) -> bool {
    for dk in -1..=1 {
        for dj in -1..=1 {
            for di in -1..=1 {
                if (di, dj, dk) != (0, 0, 0)
                    && at(c[0] + di, c[1] + dj, c[2] + dk).is_some_and(|q| q > p)
                {
                    return false;
                }
            }
        }
    }
    true
}

/// Vertex of the parabola through the logarithms of three neighbouring powers, in bins from
/// the middle one (0 where a power is zero or the three are not concave).
pub fn parabola_vertex(l: f64, m: f64, r: f64) -> f64 {
    if !(l > 0.0 && m > 0.0 && r > 0.0) {
        return 0.0;
    }
    let (l, m, r) = (l.ln(), m.ln(), r.ln());
    let den = l - 2.0 * m + r;
    if den < 0.0 {
        (0.5 * (l - r) / den).clamp(-0.5, 0.5)
    } else {
        0.0
    }
}

fn passes(
    at: &impl Fn(isize, isize, isize) -> Option<f32>,
    c: [isize; 3],
    p: f32,
    peak: f32,
    threshold: Threshold,
    dims: [usize; 3],
) -> bool {
    let (guard, train) = match threshold {
        Threshold::Dynamic { below_peak_db } => {
            return 10.0 * (peak / p).log10() <= below_peak_db as f32;
        }
        Threshold::CellAveraging { guard, train, .. }
        | Threshold::OrderedStatistic { guard, train, .. } => (guard as isize, train as isize),
    };
    let reach = guard + train;
    // Axes of one sample (a single slice) take no training cells.
    let span = |a: usize| if dims[a] > 1 { reach } else { 0 };
    let mut cells = Vec::new();
    for dk in -span(2)..=span(2) {
        for dj in -span(1)..=span(1) {
            for di in -span(0)..=span(0) {
                if di.abs().max(dj.abs()).max(dk.abs()) <= guard {
                    continue;
                }
                if let Some(q) = at(c[0] + di, c[1] + dj, c[2] + dk) {
                    cells.push(q);
                }
            }
        }
    }
    if cells.is_empty() {
        return false;
    }
    let n = cells.len() as f64;
    let noise_times_alpha = match threshold {
        Threshold::CellAveraging { pfa, .. } => {
            let mean = cells.iter().map(|&v| f64::from(v)).sum::<f64>() / n;
            mean * n * (pfa.powf(-1.0 / n) - 1.0)
        }
        Threshold::OrderedStatistic { scale_db, .. } => {
            let k = ((0.75 * n) as usize).min(cells.len() - 1);
            cells.select_nth_unstable_by(k, f32::total_cmp);
            f64::from(cells[k]) * 10f64.powf(scale_db / 10.0)
        }
        Threshold::Dynamic { .. } => 0.0,
    };
    f64::from(p) > noise_times_alpha
}
