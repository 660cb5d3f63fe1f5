//! Pictures: maximum-intensity projections of a volume (seed 001 ch. 6) and range-azimuth heat
//! maps, in dB relative to their peak, with axes in metres and a colour bar.

use crate::font;
use crate::range_azimuth::RangeAngleMap;
use crate::range_doppler::RangeDoppler;
use fusemap_core::Result;
use fusemap_core::image::{Image, PixelData};
use fusemap_core::plugin::RadarVolume;

/// The plane a projection shows; the other axis is collapsed by its maximum.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Plane {
    Xy,
    Xz,
    Yz,
}

impl Plane {
    pub fn name(self) -> &'static str {
        match self {
            Plane::Xy => "xy",
            Plane::Xz => "xz",
            Plane::Yz => "yz",
        }
    }
}

/// A 2D array to draw: `db[row * width + col]`, row 0 at the top; column `c` sits at
/// `h0 + c * h_step`, row `r` at `v0 - r * v_step` (upwards positive).
#[derive(Debug, Clone, PartialEq)]
pub struct Projection {
    pub width: usize,
    pub height: usize,
    pub db: Vec<f32>,
    pub h0: f64,
    pub h_step: f64,
    pub v0: f64,
    pub v_step: f64,
}

fn to_db(values: &[f32]) -> Vec<f32> {
    let peak = values.iter().cloned().fold(0.0f32, f32::max).max(1e-30);
    values
        .iter()
        .map(|v| 20.0 * (v.max(1e-30) / peak).log10())
        .collect()
}

/// The maximum-intensity projection of `|v|` onto `plane` (horizontal axis the first named).
pub fn project(volume: &RadarVolume, plane: Plane) -> Projection {
    let g = volume.grid;
    let [nx, ny, nz] = g.dims;
    let mag = volume.magnitudes();
    let (h, v) = match plane {
        Plane::Xy => (0, 1),
        Plane::Xz => (0, 2),
        Plane::Yz => (1, 2),
    };
    let (w, hgt) = (g.dims[h], g.dims[v]);
    let mut out = vec![0f32; w * hgt];
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let idx = [i, j, k];
                let cell = (hgt - 1 - idx[v]) * w + idx[h];
                out[cell] = out[cell].max(mag[(k * ny + j) * nx + i]);
            }
        }
    }
    Projection {
        width: w,
        height: hgt,
        db: to_db(&out),
        h0: g.origin[h],
        h_step: g.voxel,
        v0: g.origin[v] + (hgt - 1) as f64 * g.voxel,
        v_step: g.voxel,
    }
}

/// A `[row][column]` power array as dB of amplitude, row 0 at the bottom of the picture.
fn upright_db(power: &[f32], w: usize, h: usize) -> Vec<f32> {
    let mut amp = vec![0f32; w * h];
    for r in 0..h {
        for c in 0..w {
            amp[(h - 1 - r) * w + c] = power[r * w + c].sqrt();
        }
    }
    to_db(&amp)
}

/// The heat map of a range-angle map in polar form: angle (sin theta) across, range up.
pub fn heat_map(map: &RangeAngleMap) -> Projection {
    let (w, h) = (map.sines.len(), map.rows);
    Projection {
        width: w,
        height: h,
        db: upright_db(&map.values, w, h),
        h0: map.sines[0],
        h_step: map.sines[1] - map.sines[0],
        v0: (h - 1) as f64 * map.range_per_bin,
        v_step: map.range_per_bin,
    }
}

/// The heat map of a range-Doppler cube's power summed over channels: radial velocity across,
/// range up.
pub fn range_doppler_map(rd: &RangeDoppler) -> Projection {
    let (w, h) = (rd.doppler_bins, rd.range_bins);
    Projection {
        width: w,
        height: h,
        db: upright_db(&rd.power(), w, h),
        h0: rd.velocity(0.0),
        h_step: rd.velocity_per_bin,
        v0: (h - 1) as f64 * rd.range_per_bin,
        v_step: rd.range_per_bin,
    }
}

/// A perceptually ordered colour map (black, purple, red, orange, pale yellow) at `t` in [0, 1].
fn colour(t: f32) -> [u8; 3] {
    const STOPS: [[f32; 3]; 5] = [
        [0.0, 0.0, 4.0],
        [87.0, 16.0, 110.0],
        [188.0, 55.0, 84.0],
        [249.0, 142.0, 9.0],
        [252.0, 255.0, 164.0],
    ];
    let x = t.clamp(0.0, 1.0) * 4.0;
    let i = (x.floor() as usize).min(3);
    let f = x - i as f32;
    let mut c = [0u8; 3];
    for (k, v) in c.iter_mut().enumerate() {
        *v = (STOPS[i][k] + (STOPS[i + 1][k] - STOPS[i][k]) * f) as u8;
    }
    c
}

/// Renders a projection as RGB: the image scaled to about 480 px, `range_db` of dynamic range,
/// five labelled ticks per axis and a colour bar labelled in dB.
pub fn render(p: &Projection, range_db: f32) -> Result<Image> {
    let scale = (480 / p.width.max(p.height)).clamp(1, 16);
    let (iw, ih) = (p.width * scale, p.height * scale);
    let (left, bottom, right, top) = (44, 24, 64, 8);
    let (w, h) = (left + iw + right, top + ih + bottom);
    let mut rgb = vec![255u8; w * h * 3];
    let put = |x: usize, y: usize, c: [u8; 3], rgb: &mut Vec<u8>| {
        if x < w && y < h {
            rgb[(y * w + x) * 3..(y * w + x) * 3 + 3].copy_from_slice(&c);
        }
    };
    for y in 0..ih {
        for x in 0..iw {
            let v = p.db[(y / scale) * p.width + x / scale];
            put(left + x, top + y, colour(1.0 + v / range_db), &mut rgb);
        }
    }
    let black = [0, 0, 0];
    for t in 0..5 {
        let f = t as f64 / 4.0;
        // Horizontal axis ticks and labels.
        let x = left + (f * (iw - 1) as f64) as usize;
        for d in 0..4 {
            put(x, top + ih + d, black, &mut rgb);
        }
        let hv = format!("{:.2}", p.h0 + f * (p.width - 1) as f64 * p.h_step);
        font::draw(
            &mut rgb,
            w,
            x.saturating_sub(font::width(&hv, 1) / 2),
            top + ih + 6,
            &hv,
            1,
            black,
        );
        // Vertical axis.
        let y = top + (f * (ih - 1) as f64) as usize;
        for d in 0..4 {
            put(left - 1 - d, y, black, &mut rgb);
        }
        let vv = format!("{:.2}", p.v0 - f * (p.height - 1) as f64 * p.v_step);
        font::draw(
            &mut rgb,
            w,
            (left - 6).saturating_sub(font::width(&vv, 1)),
            y.saturating_sub(2),
            &vv,
            1,
            black,
        );
        // Colour bar labels, 0 dB at the top.
        let db = format!("{:.0}dB", -f as f32 * range_db + 0.0); // no "-0dB"
        font::draw(
            &mut rgb,
            w,
            left + iw + 26,
            y.saturating_sub(2),
            &db,
            1,
            black,
        );
    }
    for y in 0..ih {
        let c = colour(1.0 - y as f32 / (ih - 1).max(1) as f32);
        for x in 0..14 {
            put(left + iw + 8 + x, top + y, c, &mut rgb);
        }
    }
    Image::new(w, h, 3, PixelData::U8(rgb))
}
