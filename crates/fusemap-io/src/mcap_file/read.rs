//! MCAP reader: points, mesh and radar returns from their messages, everything else from the
//! `fusemap` metadata record.

use super::{TOPIC_MESH, TOPIC_POINTS, TOPIC_RADAR_PREFIX};
use crate::{IoError, Result};
use foxglove::Decode;
use foxglove::schemas::{PointCloud, SceneUpdate};
use fusemap_core::labelled_map::MapMetadata;
use fusemap_core::{LabelledMap, MapPoint, MapPoints, Mesh, RadarReturns};
use std::path::Path;

/// Offset of a named field of a given numeric type, if present.
fn field(
    msg: &PointCloud,
    name: &str,
    numeric: i32,
    width: usize,
    stride: usize,
) -> std::result::Result<Option<usize>, String> {
    match msg.fields.iter().find(|f| f.name == name) {
        None => Ok(None),
        Some(f) if f.r#type != numeric => Err(format!(
            "field '{name}' has numeric type {}, expected {numeric}",
            f.r#type
        )),
        Some(f) if f.offset as usize + width > stride => Err(format!(
            "field '{name}' lies outside the point stride {stride}"
        )),
        Some(f) => Ok(Some(f.offset as usize)),
    }
}

/// The cloud's point stride, checked to divide its data.
fn stride_of(msg: &PointCloud) -> std::result::Result<usize, String> {
    let stride = msg.point_stride as usize;
    if stride == 0 || !msg.data.len().is_multiple_of(stride) {
        return Err(format!(
            "{} data bytes are not a whole number of {stride}-byte points",
            msg.data.len()
        ));
    }
    Ok(stride)
}

/// Offset of the FLOAT32 field `name`, which the cloud must have.
fn needed_f32(msg: &PointCloud, name: &str, stride: usize) -> std::result::Result<usize, String> {
    field(msg, name, 7, 4, stride)?.ok_or_else(|| format!("no '{name}' field"))
}

/// The little-endian f32 at byte `o` of one point's bytes.
fn f32_at(b: &[u8], o: usize) -> f32 {
    f32::from_le_bytes([b[o], b[o + 1], b[o + 2], b[o + 3]])
}

/// Appends the points of one message; fields are looked up by name, so clouds from other
/// writers with the same field names read too. Missing fields take [`MapPoint::default`]'s
/// values; every point is checked as it is added.
fn push_points(points: &mut MapPoints, msg: &PointCloud) -> std::result::Result<(), String> {
    let stride = stride_of(msg)?;
    let need = |name: &str| needed_f32(msg, name, stride);
    let xyz = [need("x")?, need("y")?, need("z")?];
    let rgb = [
        field(msg, "red", 1, 1, stride)?,
        field(msg, "green", 1, 1, stride)?,
        field(msg, "blue", 1, 1, stride)?,
    ];
    let material = field(msg, "material", 3, 2, stride)?;
    let sensor = field(msg, "sensor", 1, 1, stride)?;
    let confidence = field(msg, "confidence", 7, 4, stride)?;
    let intensity = field(msg, "intensity", 7, 4, stride)?;
    let incidence = field(msg, "incidence", 7, 4, stride)?;
    let normal = [
        field(msg, "normal_x", 7, 4, stride)?,
        field(msg, "normal_y", 7, 4, stride)?,
        field(msg, "normal_z", 7, 4, stride)?,
    ];
    let normal = normal
        .iter()
        .all(Option::is_some)
        .then(|| normal.map(|o| o.unwrap_or(0)));
    let d = MapPoint::default();
    points.reserve(msg.data.len() / stride);
    for p in msg.data.chunks_exact(stride) {
        points
            .push(MapPoint {
                position: xyz.map(|o| f32_at(p, o)),
                rgb: [0, 1, 2].map(|k| rgb[k].map_or(d.rgb[k], |o| p[o])),
                material: material.map_or(d.material, |o| u16::from_le_bytes([p[o], p[o + 1]])),
                confidence: confidence.map_or(d.confidence, |o| f32_at(p, o)),
                intensity: intensity.map_or(d.intensity, |o| f32_at(p, o)),
                incidence: incidence.map_or(d.incidence, |o| f32_at(p, o)),
                sensor: sensor.map_or(d.sensor, |o| p[o]),
                normal: normal.map(|n| n.map(|o| f32_at(p, o))),
            })
            .map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// The radar returns `name` of one cloud with FLOAT32 fields `x y z power_db`, logged at
/// `stamp_ns`.
fn radar_returns(
    msg: &PointCloud,
    name: &str,
    stamp_ns: u64,
) -> std::result::Result<RadarReturns, String> {
    let stride = stride_of(msg)?;
    let need = |name: &str| needed_f32(msg, name, stride);
    let xyz = [need("x")?, need("y")?, need("z")?];
    let power = need("power_db")?;
    let chunks = msg.data.chunks_exact(stride);
    Ok(RadarReturns {
        name: name.into(),
        stamp_ns,
        positions: chunks.clone().map(|p| xyz.map(|o| f32_at(p, o))).collect(),
        power_db: chunks.map(|p| f32_at(p, power)).collect(),
    })
}

/// Appends one `SceneUpdate`'s triangle lists to the mesh; each entity's material comes from its
/// `material_id` metadata (0 when absent).
fn push_mesh(mesh: &mut Mesh, update: &SceneUpdate) -> std::result::Result<(), String> {
    for e in &update.entities {
        let id = e
            .metadata
            .iter()
            .find(|kv| kv.key == "material_id")
            .map(|kv| {
                kv.value
                    .parse::<u16>()
                    .map_err(|_| format!("entity '{}': bad material_id '{}'", e.id, kv.value))
            })
            .transpose()?
            .unwrap_or(0);
        for t in &e.triangles {
            let base = mesh.vertices.len() as u64;
            if !t.indices.len().is_multiple_of(3)
                || t.indices.iter().any(|&i| i as usize >= t.points.len())
            {
                return Err(format!(
                    "entity '{}': triangle indices are not triples within its {} points",
                    e.id,
                    t.points.len()
                ));
            }
            mesh.vertices.extend(
                t.points
                    .iter()
                    .map(|p| [p.x as f32, p.y as f32, p.z as f32]),
            );
            mesh.material
                .extend(std::iter::repeat_n(id, t.points.len()));
            let base =
                u32::try_from(base).map_err(|_| "mesh has more than 2^32 vertices".to_string())?;
            mesh.triangles.extend(
                t.indices
                    .chunks_exact(3)
                    .map(|c| [base + c[0], base + c[1], base + c[2]]),
            );
        }
    }
    Ok(())
}

/// Reads a map written by [`super::write_mcap`].
pub fn read_mcap(path: &Path) -> Result<LabelledMap> {
    let data = crate::input_file::read_bytes(path)?;
    if !data.starts_with(mcap::MAGIC) {
        return Err(IoError::at(path, 0, "not an MCAP file (bad magic)"));
    }
    let bad = |what: String| IoError::format(path, what);
    let summary_at = super::records::check_summary(&data, path)?;
    let summary = mcap::read::Summary::read(&data)
        .map_err(|e| IoError::at(path, summary_at, format!("reading the summary: {e}")))?
        .ok_or_else(|| bad("no summary section (file truncated or not finished)".into()))?;
    let index = summary
        .metadata_indexes
        .iter()
        .find(|m| m.name == "fusemap")
        .ok_or_else(|| bad("no 'fusemap' metadata record (not written by fusemap)".into()))?;
    let record =
        mcap::read::metadata(&data, index).map_err(|e| bad(format!("reading metadata: {e}")))?;
    let meta: MapMetadata = record
        .metadata
        .get("meta")
        .ok_or_else(|| bad("'fusemap' metadata has no 'meta' key".into()))
        .and_then(|m| serde_json::from_str(m).map_err(|e| bad(format!("fusemap metadata: {e}"))))?;
    let source = path.display().to_string();
    let mut points = MapPoints::default();
    let mut mesh = Mesh::default();
    let mut radar = Vec::new();
    super::records::for_each_message(&data, path, |channel, sequence, payload| {
        let topic = &channel.topic;
        let at = |e: String| bad(format!("{topic} message {sequence}: {e}"));
        match topic.as_str() {
            TOPIC_POINTS => {
                let cloud = PointCloud::decode(payload).map_err(|e| at(e.to_string()))?;
                push_points(&mut points, &cloud).map_err(at)
            }
            TOPIC_MESH => {
                let update = SceneUpdate::decode(payload).map_err(|e| at(e.to_string()))?;
                push_mesh(&mut mesh, &update).map_err(at)
            }
            t if t.starts_with(TOPIC_RADAR_PREFIX) => {
                let cloud = PointCloud::decode(payload).map_err(|e| at(e.to_string()))?;
                let stamp_ns = cloud.timestamp.map_or(0, |t| {
                    u64::from(t.sec()) * 1_000_000_000 + u64::from(t.nsec())
                });
                radar.push(
                    radar_returns(&cloud, &t[TOPIC_RADAR_PREFIX.len()..], stamp_ns).map_err(at)?,
                );
                Ok(())
            }
            _ => Ok(()),
        }
    })?;
    let map = LabelledMap {
        points,
        mesh: (!mesh.triangles.is_empty()).then_some(mesh),
        meta,
        radar_returns: radar,
    };
    map.validate(&source)
        .map_err(|e| IoError::content(path, e))?;
    Ok(map)
}
