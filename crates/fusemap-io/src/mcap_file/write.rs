//! MCAP writer (see the module notes for the layout).

use super::out::{Out, stamp};
use super::{
    NORMAL_FIELDS, POINT_FIELDS, RADAR_FIELDS, RADAR_STRIDE, STRIDE, STRIDE_WITH_NORMALS,
    TOPIC_MESH, TOPIC_POINTS, TOPIC_RADAR_PREFIX, TOPIC_TF, TOPIC_TRAJECTORY_PREFIX,
};
use crate::atomic::write_atomic;
use crate::{IoError, Result};
use foxglove::Encode;
use foxglove::schemas::{
    Color, FrameTransform, FrameTransforms, KeyValuePair, PackedElementField, PointCloud, Pose,
    PosesInFrame, Quaternion, SceneEntity, SceneUpdate, Timestamp, TriangleListPrimitive, Vector3,
};
use fusemap_core::{FrameTransform as Edge, LabelledMap, PoseRecord, RadarReturns};
use std::borrow::Cow;
use std::collections::BTreeMap;
use std::path::Path;

fn pose(r: &PoseRecord) -> Pose {
    let [x, y, z] = r.translation;
    let [qx, qy, qz, qw] = r.rotation_xyzw;
    Pose {
        position: Some(Vector3 { x, y, z }),
        orientation: Some(Quaternion {
            x: qx,
            y: qy,
            z: qz,
            w: qw,
        }),
    }
}

fn colour(c: [u8; 3]) -> Color {
    Color {
        r: f64::from(c[0]) / 255.0,
        g: f64::from(c[1]) / 255.0,
        b: f64::from(c[2]) / 255.0,
        a: 1.0,
    }
}

/// Appends protobuf field `tag` of wire type LEN (2) with the given length prefix.
fn put_len_field(out: &mut Vec<u8>, tag: u32, len: usize) {
    let mut key = u64::from((tag << 3) | 2);
    let mut len = len as u64;
    for v in [&mut key, &mut len] {
        while *v >= 0x80 {
            out.push((*v as u8) | 0x80);
            *v >>= 7;
        }
        out.push(*v as u8);
    }
}

/// A `foxglove.PointCloud` in the map frame at `ts` with the given stride and
/// `(name, offset, numeric type)` fields, and no data yet.
fn cloud_head<'a>(
    map: &LabelledMap,
    ts: Timestamp,
    stride: u32,
    fields: impl Iterator<Item = &'a (&'a str, u32, i32)>,
) -> PointCloud {
    PointCloud {
        timestamp: Some(ts),
        frame_id: map.meta.frame_id.clone(),
        pose: Some(pose(&PoseRecord::from(&fusemap_core::Pose::identity()))),
        point_stride: stride,
        fields: fields
            .map(|&(name, offset, t)| PackedElementField {
                name: name.into(),
                offset,
                r#type: t,
            })
            .collect(),
        data: Default::default(),
    }
}

/// The encoded `foxglove.PointCloud` of the map's points. The point bytes are appended straight
/// after the other fields (field 6, `data`, is the message's last), so the cloud exists in memory
/// once, as the message itself.
fn encode_points(path: &Path, map: &LabelledMap, ts: Timestamp) -> Result<Vec<u8>> {
    let pts = &map.points;
    let normals = pts.normals();
    let stride = if normals.is_some() {
        STRIDE_WITH_NORMALS
    } else {
        STRIDE
    };
    let fields = POINT_FIELDS
        .iter()
        .chain(normals.map_or(&[][..], |_| &NORMAL_FIELDS[..]));
    let head = cloud_head(map, ts, stride, fields);
    let data_len = pts.len() * stride as usize;
    let mut out = Vec::with_capacity(head.encoded_len().unwrap_or(256) + 16 + data_len);
    head.encode(&mut out)
        .map_err(|e| IoError::format(path, format!("encoding the point cloud: {e}")))?;
    put_len_field(&mut out, 6, data_len);
    let mut pad = [0u8; 44];
    for i in 0..pts.len() {
        let p = pts.positions()[i];
        let c = pts.rgb()[i];
        let rec = &mut pad[..stride as usize];
        rec[0..12].copy_from_slice(bytemuck::cast_slice(&p));
        rec[12..16].copy_from_slice(&[c[0], c[1], c[2], 255]);
        rec[16..18].copy_from_slice(&pts.material()[i].to_le_bytes());
        rec[18] = pts.sensor()[i];
        rec[20..24].copy_from_slice(&pts.confidence()[i].to_le_bytes());
        rec[24..28].copy_from_slice(&pts.intensity()[i].to_le_bytes());
        rec[28..32].copy_from_slice(&pts.incidence()[i].to_le_bytes());
        if let Some(ns) = normals {
            rec[32..44].copy_from_slice(bytemuck::cast_slice(&ns[i]));
        }
        out.extend_from_slice(rec);
    }
    Ok(out)
}

/// The `foxglove.PointCloud` of one radar image's returns, stamped `ts`, in the map frame.
fn radar_cloud(map: &LabelledMap, r: &RadarReturns, ts: Timestamp) -> PointCloud {
    let mut data = Vec::with_capacity(r.positions.len() * RADAR_STRIDE as usize);
    for (p, db) in r.positions.iter().zip(&r.power_db) {
        data.extend_from_slice(bytemuck::cast_slice(p));
        data.extend_from_slice(&db.to_le_bytes());
    }
    PointCloud {
        data: data.into(),
        ..cloud_head(map, ts, RADAR_STRIDE, RADAR_FIELDS.iter())
    }
}

/// One scene entity per material, each a triangle list in the material's colour. A triangle
/// belongs to the material of its first vertex; each entity lists only the vertices it uses,
/// in their original order.
fn mesh_update(map: &LabelledMap, ts: Timestamp) -> Option<SceneUpdate> {
    let mesh = map.mesh.as_ref().filter(|m| !m.triangles.is_empty())?;
    let mut by_material: BTreeMap<u16, Vec<[u32; 3]>> = BTreeMap::new();
    for t in &mesh.triangles {
        by_material
            .entry(mesh.material[t[0] as usize])
            .or_default()
            .push(*t);
    }
    let entities = by_material
        .into_iter()
        .map(|(id, tris)| {
            let mut used: Vec<u32> = tris.iter().flatten().copied().collect();
            used.sort_unstable();
            used.dedup();
            let local = |v: u32| used.binary_search(&v).unwrap_or(0) as u32;
            let name = map
                .meta
                .materials
                .get(id)
                .map_or("unknown", |m| m.name.as_str());
            SceneEntity {
                timestamp: Some(ts),
                frame_id: map.meta.frame_id.clone(),
                id: format!("mesh/{name}"),
                metadata: vec![KeyValuePair {
                    key: "material_id".into(),
                    value: id.to_string(),
                }],
                triangles: vec![TriangleListPrimitive {
                    pose: Some(pose(&PoseRecord::from(&fusemap_core::Pose::identity()))),
                    points: used
                        .iter()
                        .map(|&v| {
                            let [x, y, z] = mesh.vertices[v as usize];
                            foxglove::schemas::Point3 {
                                x: f64::from(x),
                                y: f64::from(y),
                                z: f64::from(z),
                            }
                        })
                        .collect(),
                    color: Some(colour(map.meta.materials.colour(id))),
                    colors: Vec::new(),
                    indices: tris.iter().flatten().map(|&v| local(v)).collect(),
                }],
                ..Default::default()
            }
        })
        .collect();
    Some(SceneUpdate {
        deletions: Vec::new(),
        entities,
    })
}

/// Static transforms in one message, plus one message per sample of each moving frame.
fn transforms(
    path: &Path,
    map: &LabelledMap,
    ts: Timestamp,
) -> Result<Vec<(u64, FrameTransforms)>> {
    let frames = &map.meta.frames;
    let mut statics = Vec::new();
    let mut timed = Vec::new();
    for child in frames.names() {
        match frames.parent(child) {
            Some((parent, Edge::Static(rec))) => statics.push(tf(parent, child, rec, ts)),
            Some((parent, Edge::Timed(traj))) => {
                for s in traj.samples() {
                    let rec = PoseRecord::from(&s.pose);
                    let msg = FrameTransforms {
                        transforms: vec![tf(parent, child, &rec, stamp(path, s.stamp_ns)?)],
                    };
                    timed.push((s.stamp_ns, msg));
                }
            }
            None => {}
        }
    }
    let mut out = vec![(
        0,
        FrameTransforms {
            transforms: statics,
        },
    )];
    out.extend(timed);
    Ok(out)
}

fn tf(parent: &str, child: &str, rec: &PoseRecord, ts: Timestamp) -> FrameTransform {
    let p = pose(rec);
    FrameTransform {
        timestamp: Some(ts),
        parent_frame_id: parent.into(),
        child_frame_id: child.into(),
        translation: p.position,
        rotation: p.orientation,
    }
}

/// Writes a labelled map as MCAP (atomically); `config` (TOML text of the run) is attached as
/// `config.toml` when given. The map is validated first.
pub fn write_mcap(path: &Path, map: &LabelledMap, config: Option<&str>) -> Result<()> {
    map.validate(&path.display().to_string())
        .map_err(|e| IoError::content(path, e))?;
    let t0 = map
        .meta
        .trajectories
        .values()
        .filter_map(|t| t.samples().first().map(|s| s.stamp_ns))
        .min()
        .unwrap_or(0);
    let ts = stamp(path, t0)?;
    write_atomic(path, |file| {
        let mut out = Out::create(file, path)?;
        let tf_channel = out.channel::<FrameTransforms>(TOPIC_TF)?;
        for (t, msg) in transforms(path, map, ts)? {
            out.encoded(tf_channel, t.max(t0), &msg)?;
        }
        let points = out.channel::<PointCloud>(TOPIC_POINTS)?;
        let data = encode_points(path, map, ts)?;
        out.message(points, t0, &data)?;
        drop(data);
        if let Some(update) = mesh_update(map, ts) {
            let ch = out.channel::<SceneUpdate>(TOPIC_MESH)?;
            out.encoded(ch, t0, &update)?;
        }
        for r in &map.radar_returns {
            let ch = out.channel::<PointCloud>(&format!("{TOPIC_RADAR_PREFIX}{}", r.name))?;
            let msg = radar_cloud(map, r, stamp(path, r.stamp_ns)?);
            out.encoded(ch, r.stamp_ns, &msg)?;
        }
        for (name, traj) in &map.meta.trajectories {
            let Some(last) = traj.samples().last() else {
                continue;
            };
            let ch = out.channel::<PosesInFrame>(&format!("{TOPIC_TRAJECTORY_PREFIX}{name}"))?;
            let msg = PosesInFrame {
                timestamp: Some(stamp(path, last.stamp_ns)?),
                frame_id: map.meta.frame_id.clone(),
                poses: traj
                    .samples()
                    .iter()
                    .map(|s| pose(&PoseRecord::from(&s.pose)))
                    .collect(),
            };
            out.encoded(ch, last.stamp_ns, &msg)?;
        }
        let materials = map
            .meta
            .materials
            .iter()
            .map(|m| {
                (
                    m.id.to_string(),
                    serde_json::json!({"name": m.name, "colour": m.colour}).to_string(),
                )
            })
            .collect();
        out.w
            .write_metadata(&mcap::records::Metadata {
                name: "materials".into(),
                metadata: materials,
            })
            .map_err(out.err())?;
        let meta = serde_json::to_string(&map.meta)
            .map_err(|e| IoError::format(path, format!("metadata does not serialise: {e}")))?;
        let record = BTreeMap::from([
            ("version".to_string(), env!("CARGO_PKG_VERSION").to_string()),
            ("meta".to_string(), meta),
        ]);
        out.w
            .write_metadata(&mcap::records::Metadata {
                name: "fusemap".into(),
                metadata: record,
            })
            .map_err(out.err())?;
        if let Some(cfg) = config {
            out.w
                .attach(&mcap::Attachment {
                    log_time: t0,
                    create_time: t0,
                    name: "config.toml".into(),
                    media_type: "application/toml".into(),
                    data: Cow::Borrowed(cfg.as_bytes()),
                })
                .map_err(out.err())?;
        }
        out.w.finish().map_err(out.err())?;
        Ok(())
    })
}
