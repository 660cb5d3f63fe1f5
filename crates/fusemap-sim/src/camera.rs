//! The RGB camera: a pinhole with Brown-Conrady distortion (OpenCV conventions) that traces one
//! ray per pixel, shades the surface it meets with a point light (Lambert) and adds sensor noise.
//! The multispectral camera reuses its rays and shading.

use crate::bvh::{Bvh, Hit};
use crate::materials::Optics;
use crate::scene::LightDef;
use fusemap_core::Pose;
use fusemap_core::camera::CameraModel;
use fusemap_core::image::{Image, PixelData};
use nalgebra::{Point2, Point3, Vector3};
use rand::SeedableRng;
use rand_distr::Distribution;
use rayon::prelude::*;

/// A camera placed in the map: `T_map_camera` with the camera in its optical frame.
#[derive(Debug, Clone, Copy)]
pub struct PlacedCamera {
    pub model: CameraModel,
    pub t_map_camera: Pose,
}

impl PlacedCamera {
    /// The ray through pixel coordinates `(u, v)` (pixel centres at `i + 0.5`): undistorted by
    /// [`CameraModel::unproject`], then turned into the map.
    pub fn ray(&self, u: f64, v: f64) -> (Point3<f64>, Vector3<f64>) {
        let (x, y) = self.model.unproject(&Point2::new(u, v));
        let d = self.t_map_camera.rotation * Vector3::new(x, y, 1.0).normalize();
        (self.t_map_camera * Point3::origin(), d)
    }

    /// The nearest hit through the centre of pixel `(col, row)`.
    pub fn cast(&self, bvh: &Bvh, col: usize, row: usize) -> Option<Hit> {
        self.cast_at(bvh, col as f64 + 0.5, row as f64 + 0.5)
    }

    /// The nearest hit through pixel coordinates `(u, v)`.
    pub fn cast_at(&self, bvh: &Bvh, u: f64, v: f64) -> Option<Hit> {
        let (o, d) = self.ray(u, v);
        bvh.cast(&o, &d, 1e3)
    }
}

/// Irradiance factor of a surface point: `ambient + (1 - ambient) max(0, n . l)` with `l` the
/// unit vector to the light (no shadows, no fall-off).
pub fn shading(light: &LightDef, hit: &Hit) -> f64 {
    let l = (Point3::from(light.position) - hit.point).normalize();
    light.ambient + (1.0 - light.ambient) * hit.normal.dot(&l).max(0.0)
}

/// sRGB transfer function of a linear value in `[0, 1]`.
fn srgb(v: f64) -> f64 {
    if v <= 0.003_130_8 {
        12.92 * v
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    }
}

/// Sub-samples per pixel side of the RGB renderer.
const SUPERSAMPLE: usize = 4;

/// Renders an 8-bit RGB image: linear radiance `albedo x texture x shading`, averaged over the
/// pixel's area (4 x 4 samples, as a sensor integrates light over its pixel; the pixel `i`
/// covers `[i - 1/2, i + 1/2)`, OpenCV's convention, so edges fall where the camera model
/// puts them), sRGB encoded, plus Gaussian noise of `def.noise_dn`; what sees nothing adds
/// black. Rows render in parallel,
/// each with its own random stream derived from `seed`, so the image does not depend on the
/// thread count.
pub fn render_rgb(
    bvh: &Bvh,
    optics: &Optics,
    light: &LightDef,
    cam: &PlacedCamera,
    noise_dn: f64,
    seed: u64,
) -> Image {
    let (w, h) = (cam.model.width as usize, cam.model.height as usize);
    let noise = crate::noise::gaussian(noise_dn);
    let mut data = vec![0u8; w * h * 3];
    data.par_chunks_mut(w * 3)
        .enumerate()
        .for_each(|(row, out)| {
            let mut rng = rand::rngs::StdRng::seed_from_u64(seed ^ ((row as u64) << 20));
            for col in 0..w {
                let mut rgb = [0.0; 3];
                for k in 0..SUPERSAMPLE * SUPERSAMPLE {
                    let step = |i: usize| (i as f64 + 0.5) / SUPERSAMPLE as f64 - 0.5;
                    let (u, v) = (
                        col as f64 + step(k % SUPERSAMPLE),
                        row as f64 + step(k / SUPERSAMPLE),
                    );
                    if let Some(hit) = cam.cast_at(bvh, u, v) {
                        let s = shading(light, &hit) / (SUPERSAMPLE * SUPERSAMPLE) as f64;
                        let a = optics.rgb(hit.object, &hit.point);
                        for (c, a) in rgb.iter_mut().zip(a) {
                            *c += a * s;
                        }
                    }
                }
                for k in 0..3 {
                    let v = srgb(rgb[k].clamp(0.0, 1.0)) * 255.0 + noise.sample(&mut rng);
                    out[col * 3 + k] = v.round().clamp(0.0, 255.0) as u8;
                }
            }
        });
    Image::new(w, h, 3, PixelData::U8(data))
        .unwrap_or_else(|_| Image::new(0, 0, 1, PixelData::U8(Vec::new())).expect("empty image"))
}
