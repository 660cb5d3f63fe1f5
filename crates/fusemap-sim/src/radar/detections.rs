//! Detection-level frames for radar odometry: the platform drives a path through the scene and
//! the radar reports, per frame, detections (range, azimuth, elevation, radial velocity,
//! intensity) as its own processing would: limited by the array's range and angular resolution,
//! with measurement noise, missed detections, multipath ghosts, clutter, and moving people whose
//! Doppler differs from the static scene.
//!
//! Radial velocity is positive away from the radar: `v_r = (v_target - v_radar) . u`, `u` the
//! unit line of sight. For the static scene it is minus the projection of the radar's velocity
//! on the line of sight (the relation Doppler ego-velocity estimation inverts).

use super::scatterers::{self, Scatterer};
use super::signal::{Echo, REFERENCE_AMPLITUDE, add_noise, add_pair, noise_sd};
use crate::bvh::Bvh;
use crate::error::{Result, SimError};
use crate::geometry::Geometry;
use crate::scene::Scene;
use fusemap_core::radar::{ArrayGeometry, CubeLayout, Detection, RadarCube, RadarScan};
use fusemap_core::{Pose, Trajectory};
use nalgebra::{Point3, UnitQuaternion, Vector3};
use num_complex::Complex32;
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, Poisson};
use serde::Deserialize;

/// A person walking in a straight line (a few strong scatterers on a body-height column).
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PersonDef {
    /// Position at the start of the run, map x-y, metres.
    pub start: [f64; 2],
    /// Walking velocity, m/s.
    pub velocity: [f64; 2],
}

/// Settings of a detection-level run (uses the scene's `[radar]` for array, chirp, beam, range
/// and mount on the platform).
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OdometryDef {
    /// The path, map x-y, metres; the platform drives it at `speed_mps`, facing along it.
    pub waypoints: Vec<[f64; 2]>,
    pub speed_mps: f64,
    /// Platform height, metres.
    #[serde(default)]
    pub height_m: f64,
    #[serde(default = "d_rate")]
    pub frame_rate_hz: f64,
    #[serde(default)]
    pub people: Vec<PersonDef>,
    /// Mean false alarms per frame (Poisson).
    #[serde(default = "d_clutter")]
    pub clutter_per_frame: f64,
    /// Chance that a detection also appears mirrored in the nearest wall (multipath).
    #[serde(default = "d_ghost")]
    pub ghost_probability: f64,
    #[serde(default = "d_miss")]
    pub miss_probability: f64,
    #[serde(default = "d_rn")]
    pub range_noise_m: f64,
    #[serde(default = "d_an")]
    pub angle_noise_deg: f64,
    #[serde(default = "d_vn")]
    pub velocity_noise_mps: f64,
    /// Spacing of the surface points that can be detected, metres.
    #[serde(default = "d_spacing")]
    pub landmark_spacing_m: f64,
    /// Detection threshold on `sigma / r^4` (m^-2).
    #[serde(default = "d_threshold")]
    pub threshold: f64,
    /// How many of the first frames also get a raw cube (chirps x TX x RX x samples).
    #[serde(default)]
    pub raw_frames: usize,
    /// Chirp loops per frame in the raw cubes.
    #[serde(default = "d_chirps")]
    pub chirps: usize,
}

fn d_rate() -> f64 {
    10.0
}
fn d_clutter() -> f64 {
    2.0
}
fn d_ghost() -> f64 {
    0.03
}
fn d_miss() -> f64 {
    0.1
}
fn d_rn() -> f64 {
    0.03
}
fn d_an() -> f64 {
    1.5
}
fn d_vn() -> f64 {
    0.02
}
fn d_spacing() -> f64 {
    0.25
}
fn d_threshold() -> f64 {
    2e-6
}
fn d_chirps() -> usize {
    16
}

impl OdometryDef {
    pub(crate) fn check(&self, scene: &Scene, file: &str) -> Result<()> {
        let bad = |p: &str| Err(SimError::scene(file, format!("odometry: {p}")));
        if scene.radar.is_none() {
            return bad("needs a [radar] section");
        }
        if self.waypoints.len() < 2 || path_length(&self.waypoints) <= 0.0 {
            return bad("needs at least two distinct waypoints");
        }
        if !(self.speed_mps > 0.0
            && self.frame_rate_hz > 0.0
            && self.landmark_spacing_m > 0.0
            && self.threshold > 0.0)
        {
            return bad("speed, frame rate, landmark spacing and threshold must be positive");
        }
        let probabilities = [self.ghost_probability, self.miss_probability];
        if probabilities.iter().any(|p| !(0.0..=1.0).contains(p)) || self.clutter_per_frame < 0.0 {
            return bad("probabilities must be in [0, 1] and clutter >= 0");
        }
        if let Some(room) = &scene.room
            && self
                .waypoints
                .iter()
                .any(|w| w[0] <= 0.0 || w[1] <= 0.0 || w[0] >= room.size[0] || w[1] >= room.size[1])
        {
            return bad("a waypoint lies outside the room");
        }
        Ok(())
    }

    /// Duration of the run, seconds.
    pub fn duration_s(&self) -> f64 {
        path_length(&self.waypoints) / self.speed_mps
    }

    /// `T_map_platform` at time `t`: position along the path by arc length, heading along the
    /// path smoothed over +-0.5 s so turns are gradual.
    pub fn platform(&self, t: f64) -> Pose {
        let at = |t: f64| {
            point_at(
                &self.waypoints,
                (t * self.speed_mps).clamp(0.0, path_length(&self.waypoints)),
            )
        };
        let p = at(t);
        let (a, b) = (at(t - 0.5), at(t + 0.5));
        let yaw = (b[1] - a[1]).atan2(b[0] - a[0]);
        Pose::from_parts(
            Vector3::new(p[0], p[1], self.height_m).into(),
            UnitQuaternion::from_euler_angles(0.0, 0.0, yaw),
        )
    }
}

fn path_length(w: &[[f64; 2]]) -> f64 {
    w.windows(2)
        .map(|s| ((s[1][0] - s[0][0]).powi(2) + (s[1][1] - s[0][1]).powi(2)).sqrt())
        .sum()
}

fn point_at(w: &[[f64; 2]], mut s: f64) -> [f64; 2] {
    for seg in w.windows(2) {
        let l = ((seg[1][0] - seg[0][0]).powi(2) + (seg[1][1] - seg[0][1]).powi(2)).sqrt();
        if s <= l && l > 0.0 {
            let f = s / l;
            return [
                seg[0][0] + f * (seg[1][0] - seg[0][0]),
                seg[0][1] + f * (seg[1][1] - seg[0][1]),
            ];
        }
        s -= l;
    }
    *w.last().unwrap_or(&[0.0, 0.0])
}

/// The output of a run.
#[derive(Debug, Clone)]
pub struct Run {
    pub scans: Vec<RadarScan>,
    /// `T_map_radar` per frame, stamped as the scans.
    pub truth: Trajectory,
    /// Raw cubes of the first frames (`[frame][chirp][tx][rx][sample]`), one cube per frame.
    pub raw: Vec<(u64, RadarCube)>,
    pub array: ArrayGeometry,
}

/// Angular resolution of an array along one axis: `2 / N` radians for `N` distinct virtual
/// positions at half-wavelength pitch; `None` when the array has no extent along the axis.
fn resolution(array: &ArrayGeometry, axis: usize, wavelength: f64) -> Option<f64> {
    let mut v: Vec<i64> = array
        .virtual_channels()
        .iter()
        .map(|p| (p[axis] / (wavelength / 4.0)).round() as i64)
        .collect();
    v.sort_unstable();
    v.dedup();
    (v.len() > 1).then(|| 2.0 / v.len() as f64)
}

/// A person's scatterers at time `t`.
fn person(p: &PersonDef, t: f64) -> Vec<Scatterer> {
    let v = Vector3::new(p.velocity[0], p.velocity[1], 0.0);
    let at = Point3::new(p.start[0], p.start[1], 0.0) + v * t;
    [0.9, 1.2, 1.5]
        .iter()
        .map(|&h| Scatterer {
            position: at + Vector3::z() * h,
            normal: Vector3::zeros(),
            rcs: 0.3,
            slope: 0.0,
            phase: 0.0,
            velocity: v,
            material: 0,
            boresight: None,
        })
        .collect()
}

/// Runs the detection-level simulation.
pub fn run(
    scene: &Scene,
    geometry: &Geometry,
    bvh: &Bvh,
    def: &OdometryDef,
    t0_ns: u64,
    seed: u64,
) -> Option<Run> {
    let radar = scene.radar.as_ref()?;
    let array = radar.array()?;
    let lambda = fusemap_core::radar::SPEED_OF_LIGHT / radar.chirp.start_frequency_hz;
    let (az_res, el_res) = (
        resolution(&array, 1, lambda).unwrap_or(1.0),
        resolution(&array, 2, lambda),
    );
    let range_res = radar.chirp.range_resolution_m();
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let centre = Point3::new(def.waypoints[0][0], def.waypoints[0][1], def.height_m);
    let statics = scatterers::of_scene(
        scene,
        geometry,
        &centre,
        1e6,
        def.landmark_spacing_m,
        radar.chirp.start_frequency_hz,
        &mut rng,
    );
    let normal = crate::noise::gaussian;
    let (nr, na, nv) = (
        normal(def.range_noise_m),
        normal(def.angle_noise_deg.to_radians()),
        normal(def.velocity_noise_mps),
    );
    let mount = radar.mount.pose();
    let frames = (def.duration_s() * def.frame_rate_hz).floor() as usize + 1;
    let cos_half = (radar.fov_deg / 2.0).to_radians().cos();
    let radar_at = |t: f64| def.platform(t) * mount;
    let mut scans = Vec::with_capacity(frames);
    let mut truth = Trajectory::new();
    let mut raw = Vec::new();
    let room = scene.room.as_ref().map(|r| r.size);
    for k in 0..frames {
        let t = k as f64 / def.frame_rate_hz;
        let stamp = t0_ns + (t * 1e9).round() as u64;
        let pose = radar_at(t);
        let dt = 1e-3;
        let v_radar = (radar_at(t + dt).translation.vector - radar_at(t - dt).translation.vector)
            / (2.0 * dt);
        let o = pose * Point3::origin();
        let inv = pose.inverse();
        let movers: Vec<Scatterer> = def.people.iter().flat_map(|p| person(p, t)).collect();
        // Strongest candidate per resolution cell.
        let mut cells: std::collections::BTreeMap<(i64, i64, i64), (f64, Scatterer)> =
            Default::default();
        for s in statics.iter().chain(&movers).copied() {
            let d = s.position - o;
            let r = d.norm();
            let local = inv * s.position;
            if r < 0.3 || r > radar.max_range_m || local.x / r < cos_half {
                continue;
            }
            let strength = s.rcs_towards(&o) / r.powi(4);
            if strength < def.threshold
                || scatterers::visibility(bvh, scene, &o, &s, radar.chirp.start_frequency_hz) <= 0.0
            {
                continue;
            }
            let az = local.y.atan2(local.x);
            let el = (local.z / r).asin();
            let key = (
                (r / range_res).round() as i64,
                (az / az_res).round() as i64,
                el_res.map_or(0, |e| (el / e).round() as i64),
            );
            if cells.get(&key).is_none_or(|(best, _)| strength > *best) {
                cells.insert(key, (strength, s));
            }
        }
        let measure = |p: Point3<f64>,
                       v_target: Vector3<f64>,
                       strength: f64,
                       rng: &mut rand::rngs::StdRng| {
            let d = p - o;
            let u = d.normalize();
            let local = inv * p;
            let r = d.norm();
            Detection {
                range: r + nr.sample(rng),
                azimuth: local.y.atan2(local.x) + na.sample(rng),
                elevation: if el_res.is_some() {
                    (local.z / r).asin() + na.sample(rng)
                } else {
                    0.0
                },
                radial_velocity: (v_target - v_radar).dot(&u) + nv.sample(rng),
                intensity: 10.0 * (strength / def.threshold).log10(),
            }
        };
        let mut detections = Vec::new();
        let mut echoes = Vec::new();
        for (strength, s) in cells.values() {
            echoes.push(*s);
            if rng.r#gen::<f64>() < def.miss_probability {
                continue;
            }
            detections.push(measure(s.position, s.velocity, *strength, &mut rng));
            if let Some(size) = room
                && rng.r#gen::<f64>() < def.ghost_probability
            {
                // Mirror the target in the nearest side wall: the path radar-wall-target-wall-radar.
                let p = s.position;
                let (axis, plane) = [(0, 0.0), (0, size[0]), (1, 0.0), (1, size[1])]
                    .into_iter()
                    .min_by(|a, b| (p[a.0] - a.1).abs().total_cmp(&(p[b.0] - b.1).abs()))
                    .unwrap_or((1, 0.0));
                let mut g = p;
                g[axis] = 2.0 * plane - p[axis];
                let mut v = s.velocity;
                v[axis] = -v[axis];
                let inside = inv * g;
                if inside.x > 0.3 {
                    detections.push(measure(g, v, strength / 4.0, &mut rng));
                }
            }
        }
        let clutter = Poisson::new(def.clutter_per_frame.max(1e-9))
            .map_or(0.0, |p| p.sample(&mut rng)) as usize;
        for _ in 0..clutter {
            let half = (radar.fov_deg / 2.0).to_radians();
            detections.push(Detection {
                range: rng.gen_range(0.5..radar.max_range_m),
                azimuth: rng.gen_range(-half..half),
                elevation: if el_res.is_some() {
                    rng.gen_range(-0.2..0.2)
                } else {
                    0.0
                },
                radial_velocity: normal(0.3).sample(&mut rng),
                intensity: rng.gen_range(0.0..3.0),
            });
        }
        if k < def.raw_frames {
            raw.push((
                stamp,
                raw_cube(
                    radar,
                    &array,
                    def,
                    &radar_at,
                    t,
                    &echoes,
                    seed ^ (k as u64) << 8,
                )?,
            ));
        }
        truth.push(stamp, pose).ok()?;
        scans.push(RadarScan {
            stamp_ns: stamp,
            frame_id: "radar".into(),
            detections,
        });
    }
    Some(Run {
        scans,
        truth,
        raw,
        array,
    })
}

/// One frame of raw data: `chirps` loops of TDM chirps (TX after TX), each chirp seeing the
/// radar and the targets where they are at its start, so Doppler appears across the loops.
fn raw_cube(
    radar: &crate::scene::RadarDef,
    array: &ArrayGeometry,
    def: &OdometryDef,
    radar_at: &dyn Fn(f64) -> Pose,
    t0: f64,
    targets: &[Scatterer],
    seed: u64,
) -> Option<RadarCube> {
    let (ntx, nrx, ns) = (array.tx.len(), array.rx.len(), radar.chirp.samples);
    let period = radar.chirp.idle_time_s + radar.chirp.ramp_end_time_s;
    let mut data = vec![Complex32::new(0.0, 0.0); def.chirps * ntx * nrx * ns];
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let sd = noise_sd(radar.snr_db);
    for c in 0..def.chirps {
        for (ti, tx) in array.tx.iter().enumerate() {
            let t = t0 + ((c * ntx + ti) as f64) * period;
            let pose = radar_at(t);
            let echoes: Vec<Echo> = targets
                .iter()
                .map(|s| Echo {
                    position: s.position + s.velocity * (t - t0),
                    strength: REFERENCE_AMPLITUDE
                        * s.rcs_towards(&(pose * Point3::origin())).sqrt(),
                    phase: s.phase,
                })
                .collect();
            for (ri, rx) in array.rx.iter().enumerate() {
                let at = ((c * ntx + ti) * nrx + ri) * ns;
                let out = &mut data[at..at + ns];
                add_pair(
                    &radar.chirp,
                    &(pose * tx),
                    &(pose * rx),
                    &echoes,
                    1.0,
                    0.0,
                    0.0,
                    radar.leakage,
                    out,
                );
                add_noise(out, sd, &mut rng);
            }
        }
    }
    RadarCube::new(
        CubeLayout::Frames {
            frames: 1,
            chirps: def.chirps,
            tx: ntx,
            rx: nrx,
            samples: ns,
        },
        data,
    )
    .ok()
}
