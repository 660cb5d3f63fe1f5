//! The radar's channel-calibration capture: one trihedral corner reflector at a known position
//! in an otherwise empty (anechoic) space, seen from a single radar position with the same
//! per-channel errors as the scene's scans. A MIMO radar's channel gains, phases and delays are
//! calibrated this way once, before any imaging (seed 002 section 4.1: "the MIMO channel is
//! calibrated for both amplitude and phase"): in a cluttered scene other targets in the
//! reflector's range cell would be taken for channel errors.

use crate::bvh::Bvh;
use crate::geometry::Geometry;
use crate::radar::sar::{Scan, scan};
use crate::radar::signal::ChannelErrors;
use crate::scene::{RadarScanDef, ReflectorDef, Scene};
use fusemap_core::Pose;
use nalgebra::{Point3, Vector3};

/// Edge of the calibration trihedral, metres (seed 002's 5 cm reflector).
pub const CALIBRATION_EDGE_M: f64 = 0.05;

/// Simulates the calibration capture with the reflector's apex at `apex` in the radar frame,
/// facing the radar. `None` when the scene has no radar or no material to make it of.
pub fn calibration_capture(
    scene: &Scene,
    apex: [f64; 3],
    errors: &ChannelErrors,
    seed: u64,
) -> Option<Scan> {
    let radar = scene.radar.as_ref()?;
    // The radar at the map origin's head: the map frame is the head frame.
    let t_map_radar = radar.mount.pose();
    let apex_map = t_map_radar * Point3::from(apex);
    let facing = (t_map_radar * Point3::origin()) - apex_map;
    let metal = scene
        .materials
        .iter()
        .find(|m| m.class == "metal")
        .or(scene.materials.first())?;
    let anechoic = Scene {
        room: None,
        boxes: Vec::new(),
        cylinders: Vec::new(),
        chessboards: Vec::new(),
        corner_reflectors: vec![ReflectorDef {
            material: metal.name.clone(),
            apex: apex_map.coords.into(),
            edge: CALIBRATION_EDGE_M,
            facing: Vector3::from(facing.normalize()).into(),
        }],
        ..scene.clone()
    };
    let geometry = Geometry::of_scene(&anechoic);
    let bvh = Bvh::new(&geometry);
    let one_position = RadarScanDef {
        station: 0,
        axis: [0.0, 0.0, 1.0],
        step_m: 0.0,
        steps: 1,
    };
    scan(
        &anechoic,
        &geometry,
        &bvh,
        &one_position,
        &Pose::identity(),
        errors,
        seed,
    )
}
