//! Reads a fusemap `.glb` back into a [`LabelledMap`].

use super::{EXTRAS_KEY, NAN_SENTINEL};
use crate::{IoError, Result};
use fusemap_core::labelled_map::MapMetadata;
use fusemap_core::{LabelledMap, MapPoints, Mesh};
use gltf_json as json;
use json::accessor::ComponentType;
use json::mesh::Semantic;
use json::validation::Checked;
use std::path::Path;

/// A little-endian scalar that an accessor component can hold.
trait Component: Copy {
    const TYPE: ComponentType;
    fn from_le(b: &[u8]) -> Self;
}

macro_rules! component {
    ($t:ty, $c:expr) => {
        impl Component for $t {
            const TYPE: ComponentType = $c;
            fn from_le(b: &[u8]) -> Self {
                let mut a = [0u8; std::mem::size_of::<$t>()];
                a.copy_from_slice(&b[..std::mem::size_of::<$t>()]);
                <$t>::from_le_bytes(a)
            }
        }
    };
}

component!(u8, ComponentType::U8);
component!(u16, ComponentType::U16);
component!(u32, ComponentType::U32);
component!(f32, ComponentType::F32);

struct Doc<'a> {
    root: &'a json::Root,
    blob: &'a [u8],
    path: &'a Path,
}

impl Doc<'_> {
    /// The components of accessor `index`, which must have component type `T` and `width`
    /// components per element; every offset is checked against the view and the blob.
    fn read<T: Component>(
        &self,
        index: json::Index<json::Accessor>,
        width: usize,
        what: &str,
    ) -> Result<Vec<T>> {
        let bad = |problem: String| {
            IoError::format(
                self.path,
                format!("{what} (accessor {}): {problem}", index.value()),
            )
        };
        let acc = self
            .root
            .accessors
            .get(index.value())
            .ok_or_else(|| bad("no such accessor".into()))?;
        let component = match &acc.component_type {
            Checked::Valid(c) => c.0,
            Checked::Invalid => return Err(bad("invalid component type".into())),
        };
        let components = match &acc.type_ {
            Checked::Valid(t) => t.multiplicity(),
            Checked::Invalid => return Err(bad("invalid type".into())),
        };
        if component != T::TYPE || components != width {
            return Err(bad(format!(
                "holds {components} x {component:?}, expected {width} x {:?}",
                T::TYPE
            )));
        }
        let count = acc.count.0 as usize;
        let view_index = acc
            .buffer_view
            .ok_or_else(|| bad("no buffer view (sparse accessors are not read)".into()))?;
        let view = self
            .root
            .buffer_views
            .get(view_index.value())
            .ok_or_else(|| bad("no such buffer view".into()))?;
        let elem = std::mem::size_of::<T>() * width;
        let stride = view.byte_stride.map_or(elem, |s| s.0);
        let view_start = view.byte_offset.map_or(0, |o| o.0 as usize);
        let view_len = view.byte_length.0 as usize;
        let start = view_start + acc.byte_offset.map_or(0, |o| o.0 as usize);
        let span = match count {
            0 => 0,
            n => (n - 1)
                .checked_mul(stride)
                .and_then(|v| v.checked_add(elem))
                .ok_or_else(|| bad("size overflows".into()))?,
        };
        if stride < elem
            || start
                .checked_add(span)
                .is_none_or(|end| end > view_start + view_len || end > self.blob.len())
        {
            return Err(bad(format!(
                "{count} elements of {elem} bytes (stride {stride}) at byte {start} run past the binary chunk of {} bytes",
                self.blob.len()
            )));
        }
        let mut out = Vec::with_capacity(count * width);
        let size = std::mem::size_of::<T>();
        for i in 0..count {
            let e = &self.blob[start + i * stride..start + i * stride + elem];
            out.extend(e.chunks_exact(size).map(T::from_le));
        }
        Ok(out)
    }

    fn mesh(&self, name: &str) -> Option<&json::mesh::Primitive> {
        self.root
            .meshes
            .iter()
            .find(|m| m.name.as_deref() == Some(name))
            .and_then(|m| m.primitives.first())
    }

    fn attribute(
        &self,
        p: &json::mesh::Primitive,
        semantic: &Semantic,
    ) -> Option<json::Index<json::Accessor>> {
        p.attributes
            .iter()
            .find(|(s, _)| matches!(s, Checked::Valid(x) if x == semantic))
            .map(|(_, a)| *a)
    }

    /// Fails when two attributes of `p` read one buffer view: fusemap gives every attribute
    /// its own, so a shared view means an accessor was pointed at another's data.
    fn distinct_views(&self, p: &json::mesh::Primitive, what: &str) -> Result<()> {
        let mut seen: Vec<(usize, String)> = Vec::new();
        for (semantic, index) in &p.attributes {
            let view = self
                .root
                .accessors
                .get(index.value())
                .and_then(|a| a.buffer_view)
                .map(|v| v.value());
            let name = match semantic {
                Checked::Valid(s) => format!("{s:?}"),
                Checked::Invalid => "an invalid attribute".into(),
            };
            if let Some(v) = view {
                if let Some((_, other)) = seen.iter().find(|(w, _)| *w == v) {
                    return Err(IoError::format(
                        self.path,
                        format!("{what}: {name} and {other} read the same buffer view {v}"),
                    ));
                }
                seen.push((v, name));
            }
        }
        Ok(())
    }

    /// The components of a required attribute of primitive `p` (see [`Doc::read`]).
    fn attr<T: Component>(
        &self,
        p: &json::mesh::Primitive,
        semantic: Semantic,
        width: usize,
        what: &str,
    ) -> Result<Vec<T>> {
        let index = self.required(p, &semantic, what)?;
        self.read(index, width, &format!("{what} {semantic:?}"))
    }

    fn required(
        &self,
        p: &json::mesh::Primitive,
        semantic: &Semantic,
        what: &str,
    ) -> Result<json::Index<json::Accessor>> {
        self.attribute(p, semantic).ok_or_else(|| {
            IoError::format(
                self.path,
                format!("{what}: attribute {semantic:?} is missing"),
            )
        })
    }
}

fn vec3(flat: Vec<f32>) -> Vec<[f32; 3]> {
    flat.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect()
}

fn unsentinel(v: Vec<f32>) -> Vec<f32> {
    v.into_iter()
        .map(|x| if x == NAN_SENTINEL { f32::NAN } else { x })
        .collect()
}

/// Reads a `.glb` written by [`super::write_glb`]. Files from other tools are refused with an
/// error (they lack fusemap's metadata and point attributes).
pub fn read_glb(path: &Path) -> Result<LabelledMap> {
    let data = crate::input_file::read_bytes(path)?;
    if data.len() < 12 || &data[..4] != super::GLB_MAGIC {
        return Err(IoError::at(
            path,
            0,
            "not a binary glTF file (no 'glTF' magic)",
        ));
    }
    super::container::check(&data, path)?;
    // The gltf crate's validation pass indexes accessors without bounds checks and panics on
    // a dangling index, so it is skipped: every index this reader follows is checked by `Doc`.
    let gltf = gltf::Gltf::from_slice_without_validation(&data)
        .map_err(|e| IoError::format(path, format!("invalid glTF: {e}")))?;
    let blob = gltf.blob.clone().unwrap_or_default();
    let root = gltf.document.into_json();
    let doc = Doc {
        root: &root,
        blob: &blob,
        path,
    };
    let extras = root.asset.extras.as_ref().ok_or_else(|| {
        IoError::format(
            path,
            "no fusemap metadata in the asset extras (not written by fusemap)",
        )
    })?;
    let record: serde_json::Value = serde_json::from_str(extras.get())
        .map_err(|e| IoError::format(path, format!("asset extras are not JSON: {e}")))?;
    let meta: MapMetadata = record
        .get(EXTRAS_KEY)
        .and_then(|r| r.get("meta"))
        .ok_or_else(|| {
            IoError::format(
                path,
                "no fusemap metadata in the asset extras (not written by fusemap)",
            )
        })
        .and_then(|m| {
            serde_json::from_value(m.clone())
                .map_err(|e| IoError::format(path, format!("fusemap metadata: {e}")))
        })?;
    let source = path.display().to_string();
    // Maps written since the counts were recorded say how many points and triangles they hold.
    let declared = |key: &str| record[EXTRAS_KEY].get(key).and_then(|v| v.as_u64());
    let points = match doc.mesh("points") {
        None if declared("points").is_some_and(|n| n > 0) => {
            return Err(IoError::format(
                path,
                format!(
                    "the metadata declares {} points but there is no 'points' mesh",
                    declared("points").unwrap_or(0)
                ),
            ));
        }
        None => MapPoints::default(),
        Some(p) => {
            doc.distinct_views(p, "points")?;
            let positions = vec3(doc.attr(p, Semantic::Positions, 3, "points")?);
            let rgba: Vec<u8> = doc.attr(p, Semantic::Colors(0), 4, "points")?;
            let extra = |name: &str| Semantic::Extras(name.to_owned());
            let material: Vec<u16> = doc.attr(p, extra("MATERIAL"), 1, "points")?;
            let confidence: Vec<f32> = doc.attr(p, extra("CONFIDENCE"), 1, "points")?;
            let intensity: Vec<f32> = doc.attr(p, extra("INTENSITY"), 1, "points")?;
            let incidence: Vec<f32> = doc.attr(p, extra("INCIDENCE"), 1, "points")?;
            let sensor: Vec<u8> = doc.attr(p, extra("SENSOR"), 1, "points")?;
            let normals = match doc.attribute(p, &Semantic::Normals) {
                Some(a) => Some(vec3(doc.read::<f32>(a, 3, "NORMAL")?)),
                None => None,
            };
            MapPoints::from_columns(
                positions,
                rgba.chunks_exact(4).map(|c| [c[0], c[1], c[2]]).collect(),
                material,
                confidence,
                unsentinel(intensity),
                unsentinel(incidence),
                sensor,
                normals,
                &source,
            )
            .map_err(|e| IoError::content(path, e))?
        }
    };
    let mesh = match doc.mesh("mesh") {
        None => None,
        Some(p) => {
            doc.distinct_views(p, "mesh")?;
            let vertices = vec3(doc.attr(p, Semantic::Positions, 3, "mesh")?);
            let material: Vec<u16> = doc.attr(p, Semantic::Extras("MATERIAL".into()), 1, "mesh")?;
            let idx = p
                .indices
                .ok_or_else(|| IoError::format(path, "mesh has no indices"))?;
            let flat: Vec<u32> = doc.read(idx, 1, "mesh indices")?;
            if !flat.len().is_multiple_of(3) {
                return Err(IoError::format(
                    path,
                    "mesh index count is not a multiple of 3",
                ));
            }
            Some(Mesh {
                vertices,
                triangles: flat.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
                material,
            })
        }
    };
    let found = [
        ("points", points.len()),
        ("triangles", mesh.as_ref().map_or(0, |m| m.triangles.len())),
    ];
    for (key, n) in found {
        if let Some(d) = declared(key).filter(|&d| d != n as u64) {
            return Err(IoError::format(
                path,
                format!("the metadata declares {d} {key}, the file holds {n}"),
            ));
        }
    }
    let map = LabelledMap {
        points,
        mesh,
        meta,
        radar_returns: Vec::new(),
    };
    map.validate(&source)
        .map_err(|e| IoError::content(path, e))?;
    Ok(map)
}
