//! Demosaicking a reflectance mosaic into a cube of every band at every pixel.
//!
//! - **Weighted bilinear**: band `k` at a pixel is the tent-weighted mean of the band-`k`
//!   samples within `p - 1` pixels, weights `(p - |dx|)(p - |dy|)`: on a regular `p x p` cell
//!   this is bilinear interpolation between that band's samples (the per-band tent-kernel
//!   convolution of Mihoubi et al., normalised by the weights of the samples present, so
//!   borders and masked pixels need no special case).
//! - **PPID** (pseudo-panchromatic image difference, after Mihoubi, Losson, Mathon and Macaire,
//!   2017): the same tent kernel over all samples, divided by `p^2`, weighs every band of the
//!   cell equally and gives a full-resolution pseudo-panchromatic image (PPI). Each band is the
//!   PPI plus the bilinear interpolation of that band's difference to the PPI. Bands are
//!   strongly correlated, so the difference is smooth where the image is not, and edges keep
//!   the PPI's full resolution instead of the band's `p`-times coarser sampling. As in the
//!   paper, the tent-filtered PPI is first given back its high frequencies from each pixel's
//!   own band: the mean difference to that band one cell away in the eight directions, each
//!   weighted `1 / (1 + |difference|)`.
//!
//! Masked (NaN) samples carry no weight; a band with no valid sample nearby stays NaN.

use crate::mosaic::Mosaic;
use crate::reflectance::ReflectanceMosaic;
use rayon::prelude::*;

/// Demosaicking method.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    Bilinear,
    Ppid,
}

impl Method {
    /// `bilinear` or `ppid`.
    pub fn parse(name: &str) -> Option<Self> {
        match name {
            "bilinear" => Some(Method::Bilinear),
            "ppid" => Some(Method::Ppid),
            _ => None,
        }
    }
}

/// The cube `[y][x][band]` of a mosaic.
pub fn demosaic(m: &ReflectanceMosaic, mosaic: &Mosaic, method: Method) -> Vec<f32> {
    match method {
        Method::Bilinear => tent_per_band(m.width, m.height, &m.values, mosaic),
        Method::Ppid => {
            let ppi = pseudo_panchromatic(m, mosaic);
            let diff: Vec<f32> = m.values.iter().zip(&ppi).map(|(v, p)| v - p).collect();
            let mut cube = tent_per_band(m.width, m.height, &diff, mosaic);
            let b = mosaic.bands();
            cube.par_chunks_mut(b).zip(&ppi).for_each(|(px, p)| {
                px.iter_mut().for_each(|v| *v += p);
            });
            cube
        }
    }
}

/// Offsets and tent weights of the `(2p - 1)^2` neighbourhood.
fn kernel(p: usize) -> Vec<(isize, isize, f32)> {
    let r = p as isize - 1;
    let mut k = Vec::new();
    for dy in -r..=r {
        for dx in -r..=r {
            let w = ((p as isize - dx.abs()) * (p as isize - dy.abs())) as f32;
            k.push((dx, dy, w));
        }
    }
    k
}

/// Every band at every pixel from the same band's samples, tent-weighted.
fn tent_per_band(w: usize, h: usize, values: &[f32], mosaic: &Mosaic) -> Vec<f32> {
    let b = mosaic.bands();
    let k = kernel(mosaic.period());
    let mut cube = vec![f32::NAN; w * h * b];
    cube.par_chunks_mut(w * b).enumerate().for_each(|(y, row)| {
        let mut acc = vec![0f32; b];
        let mut wsum = vec![0f32; b];
        for x in 0..w {
            acc.fill(0.0);
            wsum.fill(0.0);
            for &(dx, dy, wt) in &k {
                let (sx, sy) = (x as isize + dx, y as isize + dy);
                if sx < 0 || sy < 0 || sx as usize >= w || sy as usize >= h {
                    continue;
                }
                let (sx, sy) = (sx as usize, sy as usize);
                let v = values[sy * w + sx];
                if v.is_nan() {
                    continue;
                }
                let band = mosaic.band_at(sx, sy);
                acc[band] += wt * v;
                wsum[band] += wt;
            }
            for ((o, a), s) in row[x * b..(x + 1) * b].iter_mut().zip(&acc).zip(&wsum) {
                if *s > 0.0 {
                    *o = a / s;
                }
            }
        }
    });
    cube
}

/// The PPI (module docs): the tent-weighted mean of all valid samples around each pixel,
/// given back its high frequencies from the pixel's own band; NaN where no valid sample lies
/// within `p - 1` pixels. The LiDAR-camera calibration finds a multispectral camera's edges
/// in it.
pub fn pseudo_panchromatic(m: &ReflectanceMosaic, mosaic: &Mosaic) -> Vec<f32> {
    let (w, h) = (m.width, m.height);
    let k = kernel(mosaic.period());
    let mut ppi = vec![f32::NAN; w * h];
    ppi.par_chunks_mut(w).enumerate().for_each(|(y, row)| {
        for (x, o) in row.iter_mut().enumerate() {
            let (mut acc, mut ws) = (0f32, 0f32);
            for &(dx, dy, wt) in &k {
                let (sx, sy) = (x as isize + dx, y as isize + dy);
                if sx < 0 || sy < 0 || sx as usize >= w || sy as usize >= h {
                    continue;
                }
                let v = m.values[sy as usize * w + sx as usize];
                if !v.is_nan() {
                    acc += wt * v;
                    ws += wt;
                }
            }
            if ws > 0.0 {
                *o = acc / ws;
            }
        }
    });
    // High frequencies the tent removed, from the pixel's own band (Mihoubi et al.'s PPI
    // refinement): the weighted mean difference to the same band one cell away in the eight
    // directions, weights 1 / (1 + |difference|) so that steps are not smeared across.
    let p = mosaic.period() as isize;
    let mut refined = ppi.clone();
    refined.par_chunks_mut(w).enumerate().for_each(|(y, row)| {
        for (x, o) in row.iter_mut().enumerate() {
            let v = m.values[y * w + x];
            if v.is_nan() || o.is_nan() {
                continue;
            }
            let (mut acc, mut ws) = (0f32, 0f32);
            for (dx, dy) in [
                (-p, 0),
                (p, 0),
                (0, -p),
                (0, p),
                (-p, -p),
                (p, p),
                (-p, p),
                (p, -p),
            ] {
                let (sx, sy) = (x as isize + dx, y as isize + dy);
                if sx < 0 || sy < 0 || sx as usize >= w || sy as usize >= h {
                    continue;
                }
                let q = m.values[sy as usize * w + sx as usize];
                if q.is_nan() {
                    continue;
                }
                let g = 1.0 / (1.0 + (v - q).abs());
                acc += g * (v - q);
                ws += g;
            }
            if ws > 0.0 {
                *o += acc / ws;
            }
        }
    });
    refined
}
