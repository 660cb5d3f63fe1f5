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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Geometry;
    use crate::scene::{CameraDef, PoseDef, Scene, body_to_optical};
    use crate::spectra::band_reflectance;
    use fusemap_core::Pose;
    use fusemap_core::camera::CameraModel;

    #[test]
    fn the_filter_pattern_has_every_band_once_per_cell() {
        let mut seen = [0; 9];
        for r in 0..3 {
            for c in 0..3 {
                seen[band_at(r + 30, c + 6)] += 1;
            }
        }
        assert_eq!(seen, [1; 9]);
        assert_eq!(
            (band_at(0, 0), band_at(0, 2), band_at(1, 0), band_at(2, 2)),
            (0, 2, 3, 8)
        );
    }

    #[test]
    fn a_uniform_wall_calibrates_to_its_band_integrated_reflectance() {
        let text = r#"
name = "wood wall"
[[materials]]
id = 1
name = "oak"
class = "wood"
colour = [1, 1, 1]
albedo = [0.3, 0.2, 0.1]
[room]
size = [8.0, 8.0, 8.0]
floor = "oak"
ceiling = "oak"
walls = "oak"
"#;
        let scene = Scene::parse(text, "t").unwrap();
        let g = Geometry::of_scene(&scene);
        let bvh = Bvh::new(&g);
        let optics = Optics::new(&scene, &g, 5);
        let def = MultispectralDef {
            camera: CameraDef {
                mount: PoseDef::default(),
                width: 60,
                height: 48,
                fx: Some(60.0),
                fy: None,
                cx: Some(30.0),
                cy: Some(24.0),
                distortion: [0.0; 5],
                noise_dn: 0.0,
            },
            fwhm_nm: 15.0,
            white_electrons: 40_000.0,
            read_noise_e: 6.0,
            dark_dn: 1_000.0,
        };
        let light = LightDef {
            position: [4.0, 4.0, 4.0],
            ambient: 0.3,
        };
        // Facing the x+ wall (object 5) from the room centre; the view holds only that wall.
        let cam = PlacedCamera {
            model: CameraModel {
                width: 60,
                height: 48,
                fx: 60.0,
                fy: 60.0,
                cx: 30.0,
                cy: 24.0,
                distortion: [0.0; 5],
            },
            t_map_camera: Pose::translation(4.0, 4.0, 4.0) * body_to_optical(),
        };
        let kelvin = 3_200.0;
        let cap = capture(&bvh, &optics, &light, &cam, &def, kelvin, 11);
        let (PixelData::U16(raw), PixelData::U16(dark), PixelData::U16(white)) =
            (cap.raw.data(), cap.dark.data(), cap.white.data())
        else {
            panic!("16-bit frames expected");
        };
        let truth = optics.spectrum(5);
        for (b, &centre) in BANDS_NM.iter().enumerate() {
            let vals: Vec<f64> = (0..48 * 60)
                .filter(|i| band_at(i / 60, i % 60) == b)
                .map(|i| calibrate(raw[i], dark[i], white[i]))
                .collect();
            let n = vals.len() as f64;
            let mean = vals.iter().sum::<f64>() / n;
            let sd = (vals.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n).sqrt();
            let want = band_reflectance(truth, |nm| blackbody(nm, kelvin), centre, 15.0);
            // Within 4 standard errors of the mean of the shot- and read-noise-limited pixels.
            assert!(
                (mean - want).abs() < 4.0 * sd / n.sqrt(),
                "band {b}: {mean} vs {want} (sd {sd})"
            );
        }
    }
}
