//! Streaming `.glb` writer: the binary chunk is written view by view straight from the map's
//! columns, so peak memory stays near the size of the map itself.

use super::{CHUNK_BIN, CHUNK_JSON, EXTRAS_KEY, GLB_MAGIC, NAN_SENTINEL, Z_UP_TO_Y_UP};
use crate::atomic::{os_err, write_atomic};
use crate::{IoError, Result};
use fusemap_core::{FrameTransform, LabelledMap, MaterialTable};
use gltf_json as json;
use json::accessor::{ComponentType, GenericComponentType, Type};
use json::buffer::{Stride, Target};
use json::mesh::{Mode, Primitive, Semantic};
use json::validation::{Checked, USize64};
use std::collections::BTreeMap;
use std::io::Write;
use std::path::Path;

/// Where the bytes of one buffer view come from.
enum ViewData<'a> {
    Vec3(&'a [[f32; 3]]),
    Rgba(&'a [[u8; 3]]),
    MaterialRgba(&'a [u16], &'a MaterialTable),
    /// f32 values, NaN replaced by the sentinel.
    F32(&'a [f32]),
    /// u16 values padded to 4 bytes each.
    U16Padded(&'a [u16]),
    /// u8 values padded to 4 bytes each.
    U8Padded(&'a [u8]),
    Indices(&'a [[u32; 3]]),
    /// Trajectory positions computed when the layout is built.
    Owned(Vec<[f32; 3]>),
}

/// How an accessor reads a view: element count, component type, element type, normalisation,
/// byte stride and buffer target.
struct Layout {
    count: usize,
    component: ComponentType,
    type_: Type,
    normalized: bool,
    stride: Option<usize>,
    target: Target,
}

impl ViewData<'_> {
    /// The accessor layout of this data (padded integers get stride 4, see the module notes).
    fn layout(&self) -> Layout {
        let attr = |count, component, type_, normalized, stride| Layout {
            count,
            component,
            type_,
            normalized,
            stride,
            target: Target::ArrayBuffer,
        };
        match self {
            ViewData::Vec3(v) => attr(v.len(), ComponentType::F32, Type::Vec3, false, None),
            ViewData::Owned(v) => attr(v.len(), ComponentType::F32, Type::Vec3, false, None),
            ViewData::Rgba(v) => attr(v.len(), ComponentType::U8, Type::Vec4, true, None),
            ViewData::MaterialRgba(v, _) => {
                attr(v.len(), ComponentType::U8, Type::Vec4, true, None)
            }
            ViewData::F32(v) => attr(v.len(), ComponentType::F32, Type::Scalar, false, None),
            ViewData::U16Padded(v) => {
                attr(v.len(), ComponentType::U16, Type::Scalar, false, Some(4))
            }
            ViewData::U8Padded(v) => attr(v.len(), ComponentType::U8, Type::Scalar, false, Some(4)),
            ViewData::Indices(v) => Layout {
                target: Target::ElementArrayBuffer,
                ..attr(v.len() * 3, ComponentType::U32, Type::Scalar, false, None)
            },
        }
    }

    /// Bounds of vector data (accessor `min`/`max`, required for `POSITION`).
    fn bounds(&self) -> Option<([f32; 3], [f32; 3])> {
        match self {
            ViewData::Vec3(v) => fusemap_core::labelled_map::bounds_of(v),
            ViewData::Owned(v) => fusemap_core::labelled_map::bounds_of(v),
            _ => None,
        }
    }

    fn byte_len(&self) -> usize {
        match self {
            ViewData::Vec3(v) => v.len() * 12,
            ViewData::Owned(v) => v.len() * 12,
            ViewData::Rgba(v) => v.len() * 4,
            ViewData::MaterialRgba(v, _) => v.len() * 4,
            ViewData::F32(v) => v.len() * 4,
            ViewData::U16Padded(v) => v.len() * 4,
            ViewData::U8Padded(v) => v.len() * 4,
            ViewData::Indices(v) => v.len() * 12,
        }
    }

    fn write(&self, w: &mut impl Write) -> std::io::Result<()> {
        const CHUNK: usize = 1 << 16;
        let mut buf = Vec::with_capacity(CHUNK * 12);
        macro_rules! stream {
            ($items:expr, |$x:ident| $body:expr) => {{
                for part in $items.chunks(CHUNK) {
                    buf.clear();
                    for $x in part {
                        $body;
                    }
                    w.write_all(&buf)?;
                }
            }};
        }
        match self {
            ViewData::Vec3(v) => stream!(v, |p| buf.extend_from_slice(bytemuck::cast_slice(p))),
            ViewData::Owned(v) => stream!(v, |p| buf.extend_from_slice(bytemuck::cast_slice(p))),
            ViewData::Rgba(v) => stream!(v, |c| buf.extend_from_slice(&[c[0], c[1], c[2], 255])),
            ViewData::MaterialRgba(v, table) => stream!(v, |m| {
                let c = table.colour(*m);
                buf.extend_from_slice(&[c[0], c[1], c[2], 255])
            }),
            ViewData::F32(v) => stream!(v, |x| {
                let x = if x.is_nan() { NAN_SENTINEL } else { *x };
                buf.extend_from_slice(&x.to_le_bytes())
            }),
            ViewData::U16Padded(v) => stream!(v, |x| {
                buf.extend_from_slice(&x.to_le_bytes());
                buf.extend_from_slice(&[0, 0])
            }),
            ViewData::U8Padded(v) => stream!(v, |x| buf.extend_from_slice(&[*x, 0, 0, 0])),
            ViewData::Indices(v) => stream!(v, |t| buf.extend_from_slice(bytemuck::cast_slice(t))),
        }
        Ok(())
    }
}

/// Collects the JSON document and the views of the binary chunk.
struct Builder<'a> {
    root: json::Root,
    buffer: json::Index<json::Buffer>,
    views: Vec<ViewData<'a>>,
    offset: usize,
}

impl<'a> Builder<'a> {
    fn new() -> Self {
        let mut root = json::Root {
            asset: json::Asset {
                generator: Some(format!("fusemap {}", env!("CARGO_PKG_VERSION"))),
                ..Default::default()
            },
            ..Default::default()
        };
        let buffer = root.push(json::Buffer {
            byte_length: USize64(0),
            name: None,
            uri: None,
            extensions: None,
            extras: None,
        });
        Builder {
            root,
            buffer,
            views: Vec::new(),
            offset: 0,
        }
    }

    /// Adds a view of `data` and an accessor over it, with `min`/`max` when `bounded`.
    fn accessor(&mut self, data: ViewData<'a>, bounded: bool) -> json::Index<json::Accessor> {
        let layout = data.layout();
        let bounds = if bounded { data.bounds() } else { None };
        let len = data.byte_len();
        let view = self.root.push(json::buffer::View {
            buffer: self.buffer,
            byte_length: USize64::from(len),
            byte_offset: Some(USize64::from(self.offset)),
            byte_stride: layout.stride.map(Stride),
            name: None,
            target: Some(Checked::Valid(layout.target)),
            extensions: None,
            extras: None,
        });
        // Every view length is a multiple of 4, so offsets stay 4-byte aligned.
        self.offset += len;
        self.views.push(data);
        self.root.push(json::Accessor {
            buffer_view: Some(view),
            byte_offset: Some(USize64(0)),
            count: USize64::from(layout.count),
            component_type: Checked::Valid(GenericComponentType(layout.component)),
            extensions: None,
            extras: None,
            type_: Checked::Valid(layout.type_),
            min: bounds.map(|(lo, _)| serde_json::json!(lo)),
            max: bounds.map(|(_, hi)| serde_json::json!(hi)),
            name: None,
            normalized: layout.normalized,
            sparse: None,
        })
    }

    /// A `POSITION` accessor (with bounds).
    fn positions(&mut self, data: ViewData<'a>) -> json::Index<json::Accessor> {
        self.accessor(data, true)
    }

    /// Any other vertex attribute or index accessor.
    fn attribute(&mut self, data: ViewData<'a>) -> json::Index<json::Accessor> {
        self.accessor(data, false)
    }

    fn mesh_node(&mut self, name: &str, primitive: Primitive) -> json::Index<json::Node> {
        let mesh = self.root.push(json::Mesh {
            extensions: None,
            extras: None,
            name: Some(name.to_owned()),
            primitives: vec![primitive],
            weights: None,
        });
        self.root.push(json::Node {
            mesh: Some(mesh),
            name: Some(name.to_owned()),
            ..Default::default()
        })
    }
}

fn primitive(
    mode: Mode,
    attributes: Vec<(Semantic, json::Index<json::Accessor>)>,
    indices: Option<json::Index<json::Accessor>>,
) -> Primitive {
    Primitive {
        attributes: attributes
            .into_iter()
            .map(|(s, a)| (Checked::Valid(s), a))
            .collect::<BTreeMap<_, _>>(),
        extensions: None,
        extras: None,
        indices,
        material: None,
        mode: Checked::Valid(mode),
        targets: None,
    }
}

fn extra(name: &str) -> Semantic {
    Semantic::Extras(name.to_owned())
}

/// Nodes for the frames below `parent` in the frame tree, nested as the tree is.
fn frame_nodes(
    map: &LabelledMap,
    b: &mut Builder<'_>,
    parent: &str,
) -> Vec<json::Index<json::Node>> {
    let frames = &map.meta.frames;
    let children: Vec<String> = frames
        .names()
        .filter(|f| frames.parent(f).is_some_and(|(p, _)| p == parent))
        .map(str::to_owned)
        .collect();
    children
        .iter()
        .map(|child| {
            let nested = frame_nodes(map, b, child);
            let (translation, rotation) = match frames.parent(child).map(|(_, t)| t) {
                Some(FrameTransform::Static(rec)) => (
                    Some(rec.translation.map(|v| v as f32)),
                    Some(json::scene::UnitQuaternion(
                        rec.rotation_xyzw.map(|v| v as f32),
                    )),
                ),
                // A moving frame has no single pose; its trajectory is in the extras.
                _ => (None, None),
            };
            b.root.push(json::Node {
                name: Some(child.clone()),
                translation,
                rotation,
                children: (!nested.is_empty()).then_some(nested),
                ..Default::default()
            })
        })
        .collect()
}

/// Writes a labelled map as `.glb` (atomically). The map is validated first.
pub fn write_glb(path: &Path, map: &LabelledMap) -> Result<()> {
    map.validate(&path.display().to_string())
        .map_err(|e| IoError::content(path, e))?;
    let mut b = Builder::new();
    let mut children = Vec::new();
    let pts = &map.points;
    if !pts.is_empty() {
        let mut attrs = vec![
            (
                Semantic::Positions,
                b.positions(ViewData::Vec3(pts.positions())),
            ),
            (Semantic::Colors(0), b.attribute(ViewData::Rgba(pts.rgb()))),
            (
                extra("MATERIAL"),
                b.attribute(ViewData::U16Padded(pts.material())),
            ),
            (
                extra("CONFIDENCE"),
                b.attribute(ViewData::F32(pts.confidence())),
            ),
            (
                extra("INTENSITY"),
                b.attribute(ViewData::F32(pts.intensity())),
            ),
            (
                extra("INCIDENCE"),
                b.attribute(ViewData::F32(pts.incidence())),
            ),
            (
                extra("SENSOR"),
                b.attribute(ViewData::U8Padded(pts.sensor())),
            ),
        ];
        if let Some(normals) = pts.normals() {
            attrs.push((Semantic::Normals, b.attribute(ViewData::Vec3(normals))));
        }
        children.push(b.mesh_node("points", primitive(Mode::Points, attrs, None)));
    }
    if let Some(mesh) = map.mesh.as_ref().filter(|m| !m.triangles.is_empty()) {
        let colours = ViewData::MaterialRgba(&mesh.material, &map.meta.materials);
        let attrs = vec![
            (
                Semantic::Positions,
                b.positions(ViewData::Vec3(&mesh.vertices)),
            ),
            (Semantic::Colors(0), b.attribute(colours)),
            (
                extra("MATERIAL"),
                b.attribute(ViewData::U16Padded(&mesh.material)),
            ),
        ];
        let indices = b.attribute(ViewData::Indices(&mesh.triangles));
        children.push(b.mesh_node("mesh", primitive(Mode::Triangles, attrs, Some(indices))));
    }
    for (name, traj) in map.meta.trajectories.iter().filter(|(_, t)| t.len() >= 2) {
        let line: Vec<[f32; 3]> = traj
            .samples()
            .iter()
            .map(|s| s.pose.translation.vector.map(|v| v as f32).into())
            .collect();
        let acc = b.positions(ViewData::Owned(line));
        children.push(b.mesh_node(
            &format!("trajectory/{name}"),
            primitive(Mode::LineStrip, vec![(Semantic::Positions, acc)], None),
        ));
    }
    children.extend(frame_nodes(map, &mut b, &map.meta.frame_id));
    let root_node = b.root.push(json::Node {
        name: Some("fusemap".into()),
        rotation: Some(json::scene::UnitQuaternion(Z_UP_TO_Y_UP)),
        children: Some(children),
        ..Default::default()
    });
    let scene = b.root.push(json::Scene {
        extensions: None,
        extras: None,
        name: Some("map".into()),
        nodes: vec![root_node],
    });
    b.root.scene = Some(scene);
    let record = serde_json::json!({
        EXTRAS_KEY: {
            "version": env!("CARGO_PKG_VERSION"),
            "nan_sentinel": NAN_SENTINEL,
            "points": map.points.len(),
            "triangles": map.mesh.as_ref().map_or(0, |m| m.triangles.len()),
            "meta": map.meta,
        }
    });
    b.root.asset.extras = Some(
        serde_json::value::to_raw_value(&record)
            .map_err(|e| IoError::format(path, format!("metadata does not serialise: {e}")))?,
    );
    let bin_len = b.offset;
    if let Some(buf) = b.root.buffers.first_mut() {
        buf.byte_length = USize64::from(bin_len);
    }
    let views = std::mem::take(&mut b.views);
    if bin_len == 0 {
        // A buffer of length 0 is invalid glTF; a map with no geometry has no buffer.
        b.root.buffers.clear();
    }
    let mut json_bytes = serde_json::to_vec(&b.root)
        .map_err(|e| IoError::format(path, format!("glTF JSON does not serialise: {e}")))?;
    while json_bytes.len() % 4 != 0 {
        json_bytes.push(b' ');
    }
    let bin_chunk = if bin_len > 0 { 8 + bin_len } else { 0 };
    let total = 12 + 8 + json_bytes.len() + bin_chunk;
    let total = u32::try_from(total).map_err(|_| {
        IoError::format(
            path,
            format!("{total} bytes exceed the 4 GiB limit of a .glb"),
        )
    })?;
    write_atomic(path, |w| {
        let e = os_err(path);
        w.write_all(GLB_MAGIC).map_err(&e)?;
        w.write_all(&2u32.to_le_bytes()).map_err(&e)?;
        w.write_all(&total.to_le_bytes()).map_err(&e)?;
        w.write_all(&(json_bytes.len() as u32).to_le_bytes())
            .map_err(&e)?;
        w.write_all(&CHUNK_JSON.to_le_bytes()).map_err(&e)?;
        w.write_all(&json_bytes).map_err(&e)?;
        if bin_len > 0 {
            w.write_all(&(bin_len as u32).to_le_bytes()).map_err(&e)?;
            w.write_all(&CHUNK_BIN.to_le_bytes()).map_err(&e)?;
            for v in &views {
                v.write(w).map_err(&e)?;
            }
        }
        Ok(())
    })
}
