//! Synthetic-aperture scans: the radar steps along a line (a rail or a vertical stage) and
//! records one chirp per TX at every position, giving a `[position][tx][rx][sample]` cube.

use super::scatterers::{self, Scatterer};
use super::signal::{ChannelErrors, Echo, REFERENCE_AMPLITUDE, add_noise, add_pair, noise_sd};
use crate::bvh::Bvh;
use crate::geometry::Geometry;
use crate::scene::{RadarDef, RadarScanDef, Scene};
use fusemap_core::Pose;
use fusemap_core::radar::{Aperture, ArrayGeometry, CubeLayout, RadarCube};
use nalgebra::{Point3, Vector3};
use num_complex::Complex32;
use rand::SeedableRng;
use rayon::prelude::*;

/// A simulated scan.
#[derive(Debug, Clone)]
pub struct Scan {
    pub cube: RadarCube,
    /// Radar positions in the frame of the radar at the first step.
    pub aperture: Aperture,
    /// `T_map_radar` at each step.
    pub poses: Vec<Pose>,
    pub array: ArrayGeometry,
    /// Scatterer-samples synthesised: sum over positions of echoes x channels x samples.
    pub echo_samples: usize,
}

/// Echoes that reach the radar at `t_map_radar`: inside the beam cone, within range, visible.
pub fn echoes(
    bvh: &Bvh,
    scene: &Scene,
    def: &RadarDef,
    t_map_radar: &Pose,
    points: &[Scatterer],
) -> Vec<Echo> {
    let centre = t_map_radar * Point3::origin();
    let boresight = t_map_radar.rotation * Vector3::x();
    let cos_half = (def.fov_deg / 2.0).to_radians().cos();
    let f = def.chirp.start_frequency_hz;
    points
        .iter()
        .filter_map(|s| {
            let d = s.position - centre;
            let r = d.norm();
            if r > def.max_range_m || r < 1e-3 || boresight.dot(&d) / r < cos_half {
                return None;
            }
            let rcs = s.rcs_towards(&centre);
            let v = if rcs > 0.0 {
                scatterers::visibility(bvh, scene, &centre, s, f)
            } else {
                0.0
            };
            (v > 0.0).then(|| Echo {
                position: s.position,
                strength: REFERENCE_AMPLITUDE * rcs.sqrt() * v,
                phase: s.phase,
            })
        })
        .collect()
}

/// Runs scan `def_scan` with the scene's radar mounted on the head at `t_map_head`.
pub fn scan(
    scene: &Scene,
    geometry: &Geometry,
    bvh: &Bvh,
    def_scan: &RadarScanDef,
    t_map_head: &Pose,
    errors: &ChannelErrors,
    seed: u64,
) -> Option<Scan> {
    let def = scene.radar.as_ref()?;
    let array = def.array()?;
    let t_map_radar0 = t_map_head * def.mount.pose();
    let axis = Vector3::from(def_scan.axis).normalize();
    let offsets: Vec<Vector3<f64>> = (0..def_scan.steps)
        .map(|k| axis * (k as f64 * def_scan.step_m))
        .collect();
    let poses: Vec<Pose> = offsets
        .iter()
        .map(|o| t_map_radar0 * Pose::translation(o.x, o.y, o.z))
        .collect();
    let mid = poses[poses.len() / 2] * Point3::origin();
    let spacing = def
        .spacing_m
        .unwrap_or(0.5 * def.chirp.range_resolution_m());
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let points = scatterers::of_scene(
        scene,
        geometry,
        &mid,
        def.max_range_m + def_scan.step_m * def_scan.steps as f64,
        spacing,
        def.chirp.start_frequency_hz,
        &mut rng,
    );
    let (ntx, nrx, ns) = (array.tx.len(), array.rx.len(), def.chirp.samples);
    let per_position = ntx * nrx * ns;
    let mut data = vec![Complex32::new(0.0, 0.0); poses.len() * per_position];
    let sd = noise_sd(def.snr_db);
    let echo_count: usize = data
        .par_chunks_mut(per_position)
        .zip(poses.par_iter())
        .enumerate()
        .map(|(k, (block, pose))| {
            let found = echoes(bvh, scene, def, pose, &points);
            let mut rng = rand::rngs::StdRng::seed_from_u64(seed ^ ((k as u64 + 1) << 24));
            for (t, tx) in array.tx.iter().enumerate() {
                for (r, rx) in array.rx.iter().enumerate() {
                    let ch = t * nrx + r;
                    let out = &mut block[ch * ns..(ch + 1) * ns];
                    add_pair(
                        &def.chirp,
                        &(pose * tx),
                        &(pose * rx),
                        &found,
                        errors.gain[ch],
                        errors.phase[ch],
                        errors.range[ch],
                        def.leakage,
                        out,
                    );
                    add_noise(out, sd, &mut rng);
                }
            }
            found.len()
        })
        .sum();
    let layout = CubeLayout::Scan {
        positions: poses.len(),
        tx: ntx,
        rx: nrx,
        samples: ns,
    };
    let cube = RadarCube::new(layout, data).ok()?;
    let echo_samples = echo_count * ntx * nrx * ns;
    Some(Scan {
        cube,
        aperture: Aperture {
            positions: offsets.into_iter().map(Point3::from).collect(),
        },
        poses,
        array,
        echo_samples,
    })
}
