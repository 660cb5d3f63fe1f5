//! What each surface reflects: per-object spectra drawn from the measured samples of its class,
//! RGB albedo, and the surface textures the cameras see.

use crate::geometry::{Geometry, Texture};
use crate::scene::Scene;
use crate::spectra::{SpectralLibrary, Spectrum, glass};
use nalgebra::Point3;

/// Reflectance of the white reference board (and of the `white` class).
pub const WHITE_REFLECTANCE: f64 = 0.99;
/// What glass shows through it: a dim background (5 % flat).
const BEHIND_GLASS: f64 = 0.05;
/// Albedo of the dark and light chessboard squares.
const CHECKER: [f64; 2] = [0.04, 0.85];

/// Optical properties of every object of a scene.
#[derive(Debug, Clone)]
pub struct Optics {
    /// Per object: its reflectance spectrum (one measured sample of its class).
    spectra: Vec<Spectrum>,
    /// Per object: linear RGB albedo.
    albedo: Vec<[f64; 3]>,
    textures: Vec<Texture>,
}

/// A small integer hash (splitmix64) so each object draws its own sample, reproducibly.
fn mix(mut x: u64) -> u64 {
    x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
    x = (x ^ (x >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    x = (x ^ (x >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    x ^ (x >> 31)
}

impl Optics {
    /// Draws each object's spectrum from its class with `seed` (sample-to-sample variation of
    /// real materials); chessboards are grey-flat.
    pub fn new(scene: &Scene, geometry: &Geometry, seed: u64) -> Optics {
        let lib = SpectralLibrary::bundled();
        let mut spectra = Vec::new();
        let mut albedo = Vec::new();
        for (i, o) in geometry.objects.iter().enumerate() {
            let def = scene.materials.iter().find(|m| m.id == o.material);
            let (s, a) = match def {
                None => (Spectrum::flat(CHECKER[1]), [CHECKER[1]; 3]),
                Some(m) => {
                    let s = match m.class.as_str() {
                        "glass" => glass(&Spectrum::flat(BEHIND_GLASS)),
                        "white" => Spectrum::flat(WHITE_REFLECTANCE),
                        class => {
                            let samples = lib.samples(class).unwrap_or(&[]);
                            if samples.is_empty() {
                                Spectrum::flat(0.5)
                            } else {
                                samples
                                    [(mix(seed ^ (i as u64) << 1) % samples.len() as u64) as usize]
                            }
                        }
                    };
                    (s, m.albedo)
                }
            };
            spectra.push(s);
            albedo.push(a);
        }
        Optics {
            spectra,
            albedo,
            textures: geometry.objects.iter().map(|o| o.texture).collect(),
        }
    }

    /// Number of objects.
    pub fn len(&self) -> usize {
        self.spectra.len()
    }

    /// True for a scene without objects.
    pub fn is_empty(&self) -> bool {
        self.spectra.is_empty()
    }

    /// The reflectance spectrum of an object.
    pub fn spectrum(&self, object: u32) -> &Spectrum {
        &self.spectra[object as usize]
    }

    /// Albedo factor of the surface texture at a point (1 for plain surfaces): +-8 % smooth
    /// grain, or the chessboard's squares.
    pub fn texture(&self, object: u32, p: &Point3<f64>) -> f64 {
        match self.textures[object as usize] {
            Texture::Grain => {
                1.0 + 0.08 * ((p.x * 23.0 + p.y * 7.0).sin() * (p.y * 19.0 + p.z * 11.0).sin())
            }
            Texture::Checker {
                origin,
                x,
                y,
                square,
                ..
            } => {
                let d = p - origin;
                let (i, j) = (
                    (d.dot(&x) / square).floor() as i64,
                    (d.dot(&y) / square).floor() as i64,
                );
                // Normalised by the light squares' albedo, which the object's albedo holds.
                if (i + j).rem_euclid(2) == 0 {
                    CHECKER[0] / CHECKER[1]
                } else {
                    1.0
                }
            }
        }
    }

    /// Linear RGB albedo of an object at a point, texture included.
    pub fn rgb(&self, object: u32, p: &Point3<f64>) -> [f64; 3] {
        let t = self.texture(object, p);
        self.albedo[object as usize].map(|a| (a * t).clamp(0.0, 1.0))
    }

    /// NIR reflectivity seen by a 905 nm LiDAR: the spectrum held at its 820 nm end, times the
    /// texture.
    pub fn nir(&self, object: u32, p: &Point3<f64>) -> f64 {
        (self.spectra[object as usize].at(905.0) * self.texture(object, p)).clamp(0.0, 1.0)
    }
}
