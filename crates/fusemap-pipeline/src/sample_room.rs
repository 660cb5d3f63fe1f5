//! The bundled sample map: a 6 x 4 x 3 m box room with labelled materials, sampled as a LiDAR
//! would see it, with radar returns from a radar in the middle of the room.
//!
//! This is not the physically based simulator (that is `fusemap-sim`); it is a small,
//! deterministic generator of a map that exercises every column of the map schema, for the
//! demo, the exporters and their benchmarks.
//!
//! - Surfaces: concrete walls, a glass window (1.5 x 1.2 m), a wooden door (0.9 x 2.1 m), an
//!   80 x 80 cm metal foil plate, a ceramic-tile floor and a plasterboard ceiling.
//! - Points are spread uniformly over the surface area, displaced along the normal by Gaussian
//!   range noise (sigma [`RANGE_NOISE_M`]), coloured by material with a 25 cm checker texture and
//!   colour noise, and carry the surface normal and the label's confidence.
//! - Incidence is the angle between the normal and the ray to the sensors at the room centre.
//!   Radar intensity follows `I = R0(material) cos^2(theta) / r^2` with `R0` the normal-incidence
//!   power reflectance at 77 GHz from ITU-R P.2040 ([`fusemap_sim::radar_material`]) and 10 %
//!   multiplicative speckle; points past 65 degrees of incidence get no return (NaN).

use fusemap_core::labelled_map::MapMetadata;
use fusemap_core::{
    LabelledMap, MapPoint, MapPoints, Mesh, Pose, Provenance, Result, ScatteringCurve, Trajectory,
};
use fusemap_sim::radar_material::P2040;
use nalgebra::{Point3, Vector3};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, Normal};

/// Room size, metres (x, y, z).
pub const ROOM: [f64; 3] = [6.0, 4.0, 3.0];
/// Standard deviation of the simulated range noise, metres.
pub const RANGE_NOISE_M: f64 = 0.003;
/// Where the LiDAR and radar sit, metres in the map frame.
pub const SENSOR_POSITION: [f64; 3] = [3.0, 2.0, 1.25];
/// Radar carrier, GHz.
pub const RADAR_GHZ: f64 = 77.0;
/// Largest incidence at which the radar still sees a return.
const MAX_RADAR_INCIDENCE_DEG: f64 = 65.0;

/// A material of the sample room: id, name, display colour, radar constants.
pub struct RoomMaterial {
    /// The label written into the map.
    pub id: u16,
    /// The name the legend shows.
    pub name: &'static str,
    /// Display colour, sRGB.
    pub colour: [u8; 3],
    /// ITU-R P.2040 constants for the radar returns.
    pub radar: P2040,
}

const MATERIALS: [RoomMaterial; 6] = [
    RoomMaterial {
        id: 1,
        name: "concrete",
        colour: [150, 150, 145],
        radar: P2040::CONCRETE,
    },
    RoomMaterial {
        id: 2,
        name: "glass",
        colour: [140, 190, 220],
        radar: P2040::GLASS,
    },
    RoomMaterial {
        id: 3,
        name: "wood",
        colour: [140, 95, 55],
        radar: P2040::WOOD,
    },
    RoomMaterial {
        id: 4,
        name: "metal",
        colour: [200, 200, 210],
        radar: P2040::METAL,
    },
    // P.2040 has no ceramic tile; marble is the nearest fired-mineral entry.
    RoomMaterial {
        id: 5,
        name: "ceramic_tile",
        colour: [225, 220, 205],
        radar: P2040::MARBLE,
    },
    RoomMaterial {
        id: 6,
        name: "plasterboard",
        colour: [240, 240, 235],
        radar: P2040::PLASTERBOARD,
    },
];

/// A rectangle `[u0, u1] x [v0, v1]` (metres along a patch's edges) of another material.
struct Region {
    u: [f64; 2],
    v: [f64; 2],
    material: u16,
}

/// A planar rectangle `origin + s u_hat + t v_hat`, `s in [0, |u|]`, `t in [0, |v|]`.
struct Patch {
    origin: Vector3<f64>,
    u: Vector3<f64>,
    v: Vector3<f64>,
    /// Unit normal pointing into the room.
    normal: Vector3<f64>,
    material: u16,
    regions: Vec<Region>,
}

impl Patch {
    fn area(&self) -> f64 {
        self.u.norm() * self.v.norm()
    }

    fn material_at(&self, s: f64, t: f64) -> u16 {
        self.regions
            .iter()
            .find(|r| (r.u[0]..r.u[1]).contains(&s) && (r.v[0]..r.v[1]).contains(&t))
            .map_or(self.material, |r| r.material)
    }

    fn point(&self, s: f64, t: f64) -> Vector3<f64> {
        self.origin + self.u.normalize() * s + self.v.normalize() * t
    }
}

fn room() -> Vec<Patch> {
    let [w, d, h] = ROOM;
    let x = Vector3::x();
    let y = Vector3::y();
    let z = Vector3::z();
    let patch = |origin: Vector3<f64>,
                 u: Vector3<f64>,
                 v: Vector3<f64>,
                 normal: Vector3<f64>,
                 material,
                 regions| Patch {
        origin,
        u,
        v,
        normal,
        material,
        regions,
    };
    vec![
        patch(Vector3::zeros(), x * w, y * d, z, 5, vec![]),
        patch(z * h, x * w, y * d, -z, 6, vec![]),
        patch(Vector3::zeros(), x * w, z * h, y, 1, vec![]),
        patch(
            y * d,
            x * w,
            z * h,
            -y,
            1,
            vec![Region {
                u: [2.0, 3.5],
                v: [1.0, 2.2],
                material: 2,
            }],
        ),
        patch(
            Vector3::zeros(),
            y * d,
            z * h,
            x,
            1,
            vec![Region {
                u: [1.0, 1.9],
                v: [0.0, 2.1],
                material: 3,
            }],
        ),
        patch(
            x * w,
            y * d,
            z * h,
            -x,
            1,
            vec![Region {
                u: [1.6, 2.4],
                v: [1.0, 1.8],
                material: 4,
            }],
        ),
    ]
}

/// The sample room's material with id `id`.
pub fn material(id: u16) -> &'static RoomMaterial {
    MATERIALS
        .iter()
        .find(|m| m.id == id)
        .unwrap_or(&MATERIALS[0])
}

/// The metadata of the sample room: materials, sensors and their frames, the radar's rail scan.
fn metadata() -> Result<MapMetadata> {
    let mut meta = MapMetadata::default();
    for m in &MATERIALS {
        meta.materials.add(m.id, m.name, m.colour)?;
    }
    let [sx, sy, sz] = SENSOR_POSITION;
    meta.frames
        .add_static("map", "base", Pose::translation(sx, sy, 0.0))?;
    meta.frames
        .add_static("base", "lidar", Pose::translation(0.0, 0.0, sz))?;
    meta.frames
        .add_static("base", "radar", Pose::translation(0.0, 0.0, sz))?;
    meta.sensors.add(1, "lidar", "lidar")?;
    meta.sensors.add(2, "radar", "radar")?;
    // The radar's scan along a 0.5 m rail, 11 stops 0.1 s apart.
    let mut rail = Trajectory::new();
    for k in 0..11u64 {
        let t = 1_700_000_000_000_000_000 + k * 100_000_000;
        rail.push(t, Pose::translation(sx, sy - 0.25 + 0.05 * k as f64, sz))?;
    }
    meta.trajectories.insert("radar".into(), rail);
    Ok(meta)
}

/// A mesh of the room: two triangles per surface, and per material region two more, 2 mm in
/// front of the wall. Vertices are grouped by material, in increasing material id.
fn mesh(patches: &[Patch]) -> Mesh {
    let mut quads: Vec<(u16, [Vector3<f64>; 4])> = Vec::new();
    for p in patches {
        quads.push((
            p.material,
            [
                p.point(0.0, 0.0),
                p.point(p.u.norm(), 0.0),
                p.point(p.u.norm(), p.v.norm()),
                p.point(0.0, p.v.norm()),
            ],
        ));
        for r in &p.regions {
            let lift = p.normal * 0.002;
            quads.push((
                r.material,
                [
                    p.point(r.u[0], r.v[0]) + lift,
                    p.point(r.u[1], r.v[0]) + lift,
                    p.point(r.u[1], r.v[1]) + lift,
                    p.point(r.u[0], r.v[1]) + lift,
                ],
            ));
        }
    }
    quads.sort_by_key(|(m, _)| *m);
    let mut mesh = Mesh::default();
    for (m, corners) in quads {
        let base = mesh.vertices.len() as u32;
        mesh.vertices
            .extend(corners.iter().map(|c| [c.x as f32, c.y as f32, c.z as f32]));
        mesh.material.extend([m; 4]);
        // Counter-clockwise seen from inside when u x v points along the normal, else flipped.
        let e1 = corners[1] - corners[0];
        let e2 = corners[3] - corners[0];
        let facing_in = e1
            .cross(&e2)
            .dot(&(Vector3::from(SENSOR_POSITION) - corners[0]))
            > 0.0;
        if facing_in {
            mesh.triangles
                .extend([[base, base + 1, base + 2], [base, base + 2, base + 3]]);
        } else {
            mesh.triangles
                .extend([[base, base + 2, base + 1], [base, base + 3, base + 2]]);
        }
    }
    mesh
}

/// Generates the sample room with `n` points from `seed`; the same arguments give the same map.
pub fn generate(n: usize, seed: u64) -> Result<LabelledMap> {
    let patches = room();
    let total: f64 = patches.iter().map(Patch::area).sum();
    let cumulative: Vec<f64> = patches
        .iter()
        .scan(0.0, |acc, p| {
            *acc += p.area() / total;
            Some(*acc)
        })
        .collect();
    let mut rng = StdRng::seed_from_u64(seed);
    let range_noise = Normal::new(0.0, RANGE_NOISE_M)
        .map_err(|e| fusemap_core::CoreError::Numerical(e.to_string()))?;
    let sensor = Point3::from(SENSOR_POSITION);
    let mut points = MapPoints::default();
    points.reserve(n);
    let mut samples: Vec<Vec<(f64, f64)>> = vec![Vec::new(); MATERIALS.len() + 1];
    for _ in 0..n {
        let pick: f64 = rng.r#gen();
        let patch = &patches[cumulative
            .partition_point(|&c| c < pick)
            .min(patches.len() - 1)];
        let s = rng.gen_range(0.0..patch.u.norm());
        let t = rng.gen_range(0.0..patch.v.norm());
        let id = patch.material_at(s, t);
        let m = material(id);
        let surface = patch.point(s, t);
        let p = surface + patch.normal * range_noise.sample(&mut rng);
        let ray = sensor.coords - surface;
        let r = ray.norm();
        let cos = (patch.normal.dot(&ray) / r).clamp(0.0, 1.0);
        let incidence = cos.acos();
        let intensity = if incidence.to_degrees() <= MAX_RADAR_INCIDENCE_DEG {
            let speckle = 1.0 + 0.1 * rng.gen_range(-1.0..1.0);
            m.radar.normal_reflectance(RADAR_GHZ) * cos * cos / (r * r) * speckle
        } else {
            f64::NAN
        };
        samples[id as usize].push((incidence, intensity));
        let checker = if ((s / 0.25).floor() + (t / 0.25).floor()) as i64 % 2 == 0 {
            1.0
        } else {
            0.9
        };
        let rgb = m
            .colour
            .map(|c| (f64::from(c) * checker + rng.gen_range(-6.0..6.0)).clamp(0.0, 255.0) as u8);
        points.push(MapPoint {
            position: [p.x as f32, p.y as f32, p.z as f32],
            rgb,
            material: id,
            confidence: 1.0 - 0.3 * rng.r#gen::<f32>().powi(3),
            intensity: intensity as f32,
            incidence: incidence as f32,
            sensor: 1,
            normal: Some([
                patch.normal.x as f32,
                patch.normal.y as f32,
                patch.normal.z as f32,
            ]),
        })?;
    }
    let mut meta = metadata()?;
    let edges: Vec<f64> = (0..=9).map(|k| (k as f64 * 10.0).to_radians()).collect();
    for m in &MATERIALS {
        meta.scattering.push(ScatteringCurve::from_samples(
            m.id,
            edges.clone(),
            samples[m.id as usize].iter().copied(),
        )?);
    }
    meta.provenance.push(Provenance {
        name: "sample_room".into(),
        version: env!("CARGO_PKG_VERSION").into(),
        parameters: format!("points = {n}\nseed = {seed}\n"),
        started_unix_ns: 0,
        duration_s: 0.0,
    });
    let mut map = LabelledMap::new(points, meta, "sample room")?;
    map.mesh = Some(mesh(&patches));
    map.validate("sample room")?;
    Ok(map)
}
