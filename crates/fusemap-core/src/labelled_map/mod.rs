//! The labelled map that every plug-in feeds: points with geometry, colour, material, radar
//! scattering and source sensor, plus the tables and frames that give those columns meaning.

mod materials;
mod mesh;
mod points;
mod provenance;
mod radar_returns;
mod scattering;
mod sensors;

pub use materials::{Material, MaterialTable};
pub use mesh::Mesh;
pub use points::{MapPoint, MapPoints, columns};
pub use provenance::Provenance;
pub use radar_returns::RadarReturns;
pub use scattering::ScatteringCurve;
pub use sensors::{Sensor, SensorTable};

use crate::{CoreError, FrameTree, Result, Trajectory};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Everything about a map except its point and mesh arrays: small, and stored as JSON inside
/// exported files (glTF `extras`, an MCAP metadata record) so that a map reads back whole.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapMetadata {
    /// The frame the points and mesh are expressed in (normally `map`).
    pub frame_id: String,
    pub materials: MaterialTable,
    pub sensors: SensorTable,
    /// Sensor frames and their extrinsics, rooted at `frame_id`.
    pub frames: FrameTree,
    /// Named trajectories (e.g. `radar`, `lidar`) of a sensor frame in `frame_id`.
    pub trajectories: BTreeMap<String, Trajectory>,
    /// Per-material radar scattering against incidence angle.
    pub scattering: Vec<ScatteringCurve>,
    /// Which plug-in runs made this map, in order.
    pub provenance: Vec<Provenance>,
}

impl Default for MapMetadata {
    fn default() -> Self {
        let mut frames = FrameTree::new();
        frames.add_root("map");
        MapMetadata {
            frame_id: "map".into(),
            materials: MaterialTable::default(),
            sensors: SensorTable::default(),
            frames,
            trajectories: BTreeMap::new(),
            scattering: Vec::new(),
            provenance: Vec::new(),
        }
    }
}

/// The shared map. Build it with [`LabelledMap::new`] and check it with
/// [`LabelledMap::validate`]; every writer and reader in `fusemap-io` validates.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LabelledMap {
    pub points: MapPoints,
    pub mesh: Option<Mesh>,
    pub meta: MapMetadata,
    /// The radar images' returns in the map frame, one set per image (MCAP carries them;
    /// glTF and PLY hold the map points only).
    pub radar_returns: Vec<RadarReturns>,
}

impl LabelledMap {
    /// A map of the given points with default tables; the result is validated.
    pub fn new(points: MapPoints, meta: MapMetadata, source: &str) -> Result<Self> {
        let map = LabelledMap {
            points,
            mesh: None,
            meta,
            radar_returns: Vec::new(),
        };
        map.validate(source)?;
        Ok(map)
    }

    /// Checks every cross-reference: material and sensor ids exist in their tables, the mesh
    /// indices are in range, scattering curves name known materials, the map frame exists, and
    /// the radar returns are well formed with distinct names.
    /// Column-level invariants (finite positions, value ranges) are checked by [`MapPoints`] and
    /// [`Mesh`] again here so a map assembled by hand cannot slip through. `source` names the
    /// input in the error.
    pub fn validate(&self, source: &str) -> Result<()> {
        self.points.validate(source)?;
        let materials = &self.meta.materials;
        if let Some((i, id)) = self
            .points
            .material()
            .iter()
            .enumerate()
            .find(|(_, id)| !materials.contains(**id))
        {
            return Err(CoreError::invalid(
                source,
                format!("point {i} has material id {id}, which the material table lacks"),
            ));
        }
        if let Some((i, id)) = self
            .points
            .sensor()
            .iter()
            .enumerate()
            .find(|(_, id)| self.meta.sensors.get(**id).is_none())
        {
            return Err(CoreError::invalid(
                source,
                format!("point {i} has sensor id {id}, which the sensor table lacks"),
            ));
        }
        if let Some(mesh) = &self.mesh {
            mesh.validate(source)?;
            if let Some(id) = mesh.material.iter().find(|id| !materials.contains(**id)) {
                return Err(CoreError::invalid(
                    source,
                    format!("mesh uses material id {id}, which the material table lacks"),
                ));
            }
        }
        for curve in &self.meta.scattering {
            curve.validate(source)?;
            if !materials.contains(curve.material) {
                return Err(CoreError::invalid(
                    source,
                    format!(
                        "scattering curve for unknown material id {}",
                        curve.material
                    ),
                ));
            }
        }
        if !self.meta.frames.contains(&self.meta.frame_id) {
            return Err(CoreError::invalid(
                source,
                format!(
                    "map frame '{}' is not in the frame tree",
                    self.meta.frame_id
                ),
            ));
        }
        for s in self.meta.sensors.iter() {
            if s.id != 0 && !self.meta.frames.contains(&s.frame) {
                return Err(CoreError::invalid(
                    source,
                    format!("sensor '{}' names unknown frame '{}'", s.name, s.frame),
                ));
            }
        }
        let mut names = std::collections::BTreeSet::new();
        for r in &self.radar_returns {
            r.validate(source)?;
            if !names.insert(r.name.as_str()) {
                return Err(CoreError::invalid(
                    source,
                    format!("two radar returns are named '{}'", r.name),
                ));
            }
        }
        Ok(())
    }

    /// Axis-aligned bounds `(min, max)` of the points, `None` when there are none.
    pub fn bounds(&self) -> Option<([f32; 3], [f32; 3])> {
        bounds_of(self.points.positions())
    }
}

/// Axis-aligned bounds of positions, `None` for an empty slice.
pub fn bounds_of(positions: &[[f32; 3]]) -> Option<([f32; 3], [f32; 3])> {
    let first = *positions.first()?;
    Some(
        positions
            .iter()
            .fold((first, first), |(mut lo, mut hi), p| {
                for k in 0..3 {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
                (lo, hi)
            }),
    )
}
