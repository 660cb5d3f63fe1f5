//! glTF 2.0 binary (`.glb`) export and import of a [`fusemap_core::LabelledMap`].
//!
//! Layout of a fusemap `.glb`:
//! - one scene whose root node `fusemap` carries the rotation `[-0.7071, 0, 0, 0.7071]` (xyzw)
//!   that turns the map's Z-up frame into glTF's Y-up;
//! - under it, node `points` with mesh `points`: one POINTS primitive with `POSITION`,
//!   `COLOR_0` (normalised u8 RGBA), `NORMAL` when the map has normals, and the application
//!   attributes `_MATERIAL` (u16), `_CONFIDENCE`, `_INTENSITY`, `_INCIDENCE` (f32) and `_SENSOR`
//!   (u8). Integer attributes sit in views of byte stride 4 so every element is 4-byte aligned,
//!   as the Khronos validator requires of vertex attributes;
//! - node `mesh` (TRIANGLES, `COLOR_0` by material, `_MATERIAL`), one node per trajectory
//!   (LINE_STRIP through its positions), and one node per sensor frame, nested as the frame tree
//!   is, with its static transform;
//! - the map's [`fusemap_core::labelled_map::MapMetadata`] (material table, sensors, frames and
//!   calibration, trajectories, scattering curves, provenance) as JSON in the asset's `extras`
//!   under `fusemap`.
//!
//! glTF forbids NaN in accessors, so NaN intensity ("no radar return") and NaN incidence are
//! written as [`NAN_SENTINEL`] and read back as NaN; both quantities are never negative.

mod container;
mod read;
mod write;

pub use read::read_glb;
pub use write::write_glb;

/// Stored in place of NaN in float attributes (radar intensity and incidence are `>= 0`).
pub const NAN_SENTINEL: f32 = -1.0;

/// Root-node rotation from Z-up (REP 103) to glTF's Y-up: -90 degrees about x, as xyzw.
pub const Z_UP_TO_Y_UP: [f32; 4] = [
    -std::f32::consts::FRAC_1_SQRT_2,
    0.0,
    0.0,
    std::f32::consts::FRAC_1_SQRT_2,
];

/// Key of fusemap's record in the asset extras.
const EXTRAS_KEY: &str = "fusemap";

/// GLB container constants (glTF 2.0 spec, section 4.4).
const GLB_MAGIC: &[u8; 4] = b"glTF";
const CHUNK_JSON: u32 = 0x4E4F_534A;
const CHUNK_BIN: u32 = 0x004E_4942;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_map::{assert_same_map, test_map};
    use fusemap_core::LabelledMap;

    #[test]
    fn round_trip_keeps_everything() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("map.glb");
        let map = test_map(500);
        write_glb(&f, &map).unwrap();
        assert_same_map(&map, &read_glb(&f).unwrap());
    }

    #[test]
    fn layout_follows_the_documented_shape() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("map.glb");
        write_glb(&f, &test_map(10)).unwrap();
        // An independent look at the JSON chunk, without fusemap's reader.
        let data = std::fs::read(&f).unwrap();
        assert_eq!(&data[..4], b"glTF");
        assert_eq!(
            u32::from_le_bytes(data[8..12].try_into().unwrap()) as usize,
            data.len()
        );
        let json_len = u32::from_le_bytes(data[12..16].try_into().unwrap()) as usize;
        let doc: serde_json::Value = serde_json::from_slice(&data[20..20 + json_len]).unwrap();
        let root = &doc["nodes"][doc["scenes"][0]["nodes"][0].as_u64().unwrap() as usize];
        assert_eq!(root["name"], "fusemap");
        assert!(
            (root["rotation"][0].as_f64().unwrap() + std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-6
        );
        let points = doc["meshes"]
            .as_array()
            .unwrap()
            .iter()
            .find(|m| m["name"] == "points")
            .unwrap();
        let prim = &points["primitives"][0];
        assert_eq!(prim["mode"], 0);
        for a in [
            "POSITION",
            "COLOR_0",
            "NORMAL",
            "_MATERIAL",
            "_CONFIDENCE",
            "_INTENSITY",
            "_INCIDENCE",
            "_SENSOR",
        ] {
            assert!(prim["attributes"][a].is_u64(), "missing {a}");
        }
        let mat = &doc["accessors"][prim["attributes"]["_MATERIAL"].as_u64().unwrap() as usize];
        assert_eq!(mat["componentType"], 5123);
        assert_eq!(
            doc["bufferViews"][mat["bufferView"].as_u64().unwrap() as usize]["byteStride"],
            4
        );
        let modes: Vec<u64> = doc["meshes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|m| m["primitives"][0]["mode"].as_u64().unwrap_or(4))
            .collect();
        assert!(modes.contains(&3) && modes.contains(&4), "{modes:?}");
        assert!(doc["asset"]["extras"]["fusemap"]["meta"]["materials"].is_array());
        let names: Vec<&str> = doc["nodes"]
            .as_array()
            .unwrap()
            .iter()
            .filter_map(|n| n["name"].as_str())
            .collect();
        for frame in ["base", "lidar", "radar"] {
            assert!(names.contains(&frame), "{names:?}");
        }
    }

    #[test]
    fn empty_map_writes_a_file_without_buffers() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("empty.glb");
        write_glb(&f, &LabelledMap::default()).unwrap();
        let back = read_glb(&f).unwrap();
        assert!(back.points.is_empty() && back.mesh.is_none());
    }

    #[test]
    fn corrupt_files_are_errors() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("map.glb");
        write_glb(&f, &test_map(50)).unwrap();
        let good = std::fs::read(&f).unwrap();
        let bad = dir.path().join("bad.glb");
        for (i, bytes) in [
            b"glTX\x02\0\0\0".to_vec(),
            good[..good.len() - 100].to_vec(),
            good[..40].to_vec(),
            {
                let mut v = good.clone();
                v[30] = b'#';
                v
            },
        ]
        .into_iter()
        .enumerate()
        {
            std::fs::write(&bad, bytes).unwrap();
            let e = read_glb(&bad).unwrap_err().to_string();
            assert!(e.contains("bad.glb"), "case {i}: {e}");
        }
    }

    /// Edits a glb's JSON chunk and rebuilds the container around it.
    fn edit_json(glb: &[u8], edit: impl Fn(&mut serde_json::Value)) -> Vec<u8> {
        let json_len = u32::from_le_bytes(glb[12..16].try_into().unwrap()) as usize;
        let mut doc: serde_json::Value = serde_json::from_slice(&glb[20..20 + json_len]).unwrap();
        edit(&mut doc);
        let mut json = serde_json::to_vec(&doc).unwrap();
        while !json.len().is_multiple_of(4) {
            json.push(b' ');
        }
        let bin = &glb[20 + json_len..];
        let mut out = glb[..8].to_vec();
        out.extend_from_slice(&((12 + 8 + json.len() + bin.len()) as u32).to_le_bytes());
        out.extend_from_slice(&(json.len() as u32).to_le_bytes());
        out.extend_from_slice(b"JSON");
        out.extend_from_slice(&json);
        out.extend_from_slice(bin);
        out
    }

    /// A map whose point mesh was renamed is not an empty map, and an accessor pointed at
    /// another attribute's buffer view does not give that attribute's values.
    #[test]
    fn a_missing_point_mesh_or_an_aliased_view_is_an_error() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("map.glb");
        write_glb(&f, &test_map(50)).unwrap();
        let good = std::fs::read(&f).unwrap();
        let bad = dir.path().join("bad.glb");
        let renamed = edit_json(&good, |doc| {
            for m in doc["meshes"].as_array_mut().unwrap() {
                if m["name"] == "points" {
                    m["name"] = "pointz".into();
                }
            }
        });
        std::fs::write(&bad, renamed).unwrap();
        let e = read_glb(&bad).unwrap_err().to_string();
        assert!(
            e.contains("bad.glb") && e.contains("no 'points' mesh"),
            "{e}"
        );
        let aliased = edit_json(&good, |doc| {
            let m = doc["meshes"]
                .as_array()
                .unwrap()
                .iter()
                .position(|m| m["name"] == "points")
                .unwrap();
            let attrs = doc["meshes"][m]["primitives"][0]["attributes"].clone();
            let conf = attrs["_CONFIDENCE"].as_u64().unwrap() as usize;
            let inten = attrs["_INTENSITY"].as_u64().unwrap() as usize;
            let view = doc["accessors"][conf]["bufferView"].clone();
            doc["accessors"][inten]["bufferView"] = view;
        });
        std::fs::write(&bad, aliased).unwrap();
        let e = read_glb(&bad).unwrap_err().to_string();
        assert!(e.contains("same buffer view"), "{e}");
        // The edit itself keeps a readable file.
        std::fs::write(&bad, edit_json(&good, |_| {})).unwrap();
        assert_eq!(read_glb(&bad).unwrap().points.len(), 50);
    }
}
