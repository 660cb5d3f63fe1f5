//! The 9-band snapshot multispectral camera: a 3 x 3 multispectral filter array (MSFA) over a
//! 16-bit sensor, Gaussian band responses, an illuminant that can change between captures, shot
//! and read noise, and the dark and white reference frames that reflectance calibration needs.
//!
//! Band `k` (0-based, centres [`BANDS_NM`]) sits at pixel offset `(row % 3, col % 3) =
//! (k / 3, k % 3)` of every 3 x 3 cell. A pixel seeing reflectance `R` under illuminant `E`
//! collects `e = W s (sum E R S_k) / max_j (sum E S_j)` electrons, `W` the white level, `s` the
//! shading; it reads `DN = dark + e + N(0, sqrt(e)) + N(0, read noise)`. The white frame is the
//! same capture with every surface replaced by a 99 % white board (a board held where the scene
//! is, as done in practice), so `(F - F_dark) / (F_white - F_dark) x 0.99` recovers the
//! band-integrated reflectance `sum E R S_k / sum E S_k`.

use crate::bvh::Bvh;
use crate::camera::{PlacedCamera, shading};
use crate::materials::{Optics, WHITE_REFLECTANCE};
use crate::scene::{LightDef, MultispectralDef};
use crate::spectra::{Spectrum, band_signal, blackbody};
use fusemap_core::image::{Image, PixelData};
use rand::SeedableRng;
use rand_distr::Distribution;
use rayon::prelude::*;

/// Band centres of the 9-band camera, nm.
pub const BANDS_NM: [f64; 9] = [
    633.0, 653.0, 674.0, 690.0, 712.0, 732.0, 745.0, 764.0, 781.0,
];

/// The band at a raw pixel.
pub fn band_at(row: usize, col: usize) -> usize {
    3 * (row % 3) + col % 3
}

/// One capture: the raw mosaic, its dark and white references, and the material id each pixel
/// sees (0 for nothing).
#[derive(Debug, Clone)]
pub struct Capture {
    pub raw: Image,
    pub dark: Image,
    pub white: Image,
    pub labels: Image,
}

/// Which reflectance a frame uses: the scene's, or the white board's everywhere.
#[derive(Clone, Copy, PartialEq)]
enum Frame {
    Scene,
    White,
    Dark,
}

/// Captures the scene under a black-body illuminant of `kelvin`.
pub fn capture(
    bvh: &Bvh,
    optics: &Optics,
    light: &LightDef,
    cam: &PlacedCamera,
    def: &MultispectralDef,
    kelvin: f64,
    seed: u64,
) -> Capture {
    let e = |nm: f64| blackbody(nm, kelvin);
    let white_signal: Vec<f64> = BANDS_NM
        .iter()
        .map(|&c| band_signal(&Spectrum::flat(WHITE_REFLECTANCE), e, c, def.fwhm_nm))
        .collect();
    let norm = white_signal.iter().cloned().fold(f64::MIN, f64::max) / WHITE_REFLECTANCE;
    let (w, h) = (cam.model.width as usize, cam.model.height as usize);
    // Hits once per pixel; the three frames differ only in reflectance and noise.
    let hits: Vec<Option<(f64, u32, u16)>> = (0..w * h)
        .into_par_iter()
        .map(|i| {
            cam.cast(bvh, i % w, i / w)
                .map(|hit| (shading(light, &hit), hit.object, hit.material))
        })
        .collect();
    // Band signals per object, computed once.
    let per_object: Vec<[f64; 9]> = (0..optics.len())
        .map(|o| {
            let s = optics.spectrum(o as u32);
            BANDS_NM.map(|c| band_signal(s, e, c, def.fwhm_nm))
        })
        .collect();
    let frame = |kind: Frame, stream: u64| {
        let read = crate::noise::gaussian(def.read_noise_e);
        let mut data = vec![0u16; w * h];
        data.par_chunks_mut(w).enumerate().for_each(|(row, out)| {
            let mut rng =
                rand::rngs::StdRng::seed_from_u64(seed ^ (stream << 40) ^ ((row as u64) << 16));
            for (col, px) in out.iter_mut().enumerate() {
                let b = band_at(row, col);
                let electrons = match (kind, hits[row * w + col]) {
                    (Frame::Dark, _) | (_, None) => 0.0,
                    (Frame::Scene, Some((s, o, _))) => {
                        def.white_electrons * s * per_object[o as usize][b] / norm
                    }
                    (Frame::White, Some((s, _, _))) => {
                        def.white_electrons * s * white_signal[b] / norm
                    }
                };
                let shot = if electrons > 0.0 {
                    crate::noise::gaussian(electrons.sqrt()).sample(&mut rng)
                } else {
                    0.0
                };
                let dn = def.dark_dn + electrons + shot + read.sample(&mut rng);
                *px = dn.round().clamp(0.0, 65_535.0) as u16;
            }
        });
        Image::new(w, h, 1, PixelData::U16(data))
    };
    let labels: Vec<u8> = hits
        .iter()
        .map(|h| h.map_or(0, |(_, _, m)| m.min(255) as u8))
        .collect();
    let empty = || Image::new(0, 0, 1, PixelData::U16(Vec::new())).expect("empty image");
    Capture {
        raw: frame(Frame::Scene, 1).unwrap_or_else(|_| empty()),
        dark: frame(Frame::Dark, 2).unwrap_or_else(|_| empty()),
        white: frame(Frame::White, 3).unwrap_or_else(|_| empty()),
        labels: Image::new(w, h, 1, PixelData::U8(labels)).unwrap_or_else(|_| empty()),
    }
}

/// Reflectance calibration of one raw pixel: `(F - F_dark) / (F_white - F_dark) x 0.99`.
pub fn calibrate(raw: u16, dark: u16, white: u16) -> f64 {
    let denom = f64::from(white) - f64::from(dark);
    if denom <= 0.0 {
        f64::NAN
    } else {
        (f64::from(raw) - f64::from(dark)) / denom * WHITE_REFLECTANCE
    }
}
