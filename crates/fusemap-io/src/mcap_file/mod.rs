//! MCAP export and import of a [`fusemap_core::LabelledMap`] for Foxglove and ROS 2 tools.
//!
//! Messages are protobuf-encoded with Foxglove's own schemas (the `foxglove` crate's generated
//! types and descriptor sets), because protobuf is Foxglove's native encoding, needs no base64
//! for binary point data (JSON would add a third to the size) and every MCAP reader with
//! protobuf support decodes it from the embedded descriptors. Chunks are zstd-compressed.
//!
//! | topic | schema | content |
//! |---|---|---|
//! | `/map/points` | `foxglove.PointCloud` | every point; fields `x y z` (f32), `red green blue alpha` (u8), `material` (u16), `sensor` (u8), `confidence intensity incidence` (f32), `normal_x normal_y normal_z` (f32, when present) |
//! | `/map/mesh` | `foxglove.SceneUpdate` | one entity `mesh/<material>` per material, a triangle list in its display colour, metadata `material_id` |
//! | `/tf` | `foxglove.FrameTransforms` | every static frame; one message per sample of a moving frame |
//! | `/trajectory/<name>` | `foxglove.PosesInFrame` | each trajectory in the map frame |
//! | `/radar/<name>` | `foxglove.PointCloud` | each radar image's returns in the map frame, at its capture time; fields `x y z power_db` (f32) |
//!
//! Metadata record `materials` maps each material id to `{"name", "colour"}` JSON; record
//! `fusemap` holds the whole [`fusemap_core::labelled_map::MapMetadata`] as JSON (key `meta`),
//! which is what the reader restores tables, frames and trajectories from. The run configuration,
//! when given, is attached as `config.toml`.
//!
//! Map messages are stamped with the earliest trajectory time (0 when there is none), so the
//! map, its frames and its trajectories share one timeline in Foxglove.

pub(crate) mod out;
mod read;
pub(crate) mod records;
mod write;

pub use read::read_mcap;
pub use write::write_mcap;

/// Topic of the point cloud.
pub const TOPIC_POINTS: &str = "/map/points";
/// Topic of the mesh.
pub const TOPIC_MESH: &str = "/map/mesh";
/// Topic of the frame transforms.
pub const TOPIC_TF: &str = "/tf";
/// Prefix of the trajectory topics.
pub const TOPIC_TRAJECTORY_PREFIX: &str = "/trajectory/";
/// Prefix of the radar-returns topics.
pub const TOPIC_RADAR_PREFIX: &str = "/radar/";

/// Byte layout of one radar return, as [`POINT_FIELDS`]: position and power, all FLOAT32.
const RADAR_FIELDS: [(&str, u32, i32); 4] =
    [("x", 0, 7), ("y", 4, 7), ("z", 8, 7), ("power_db", 12, 7)];
/// Radar return stride.
const RADAR_STRIDE: u32 = 16;

/// Byte layout of one point in the `/map/points` data: `(field, offset, foxglove numeric type)`.
/// Numeric types: UINT8 1, UINT16 3, FLOAT32 7.
const POINT_FIELDS: [(&str, u32, i32); 12] = [
    ("x", 0, 7),
    ("y", 4, 7),
    ("z", 8, 7),
    ("red", 12, 1),
    ("green", 13, 1),
    ("blue", 14, 1),
    ("alpha", 15, 1),
    ("material", 16, 3),
    ("sensor", 18, 1),
    ("confidence", 20, 7),
    ("intensity", 24, 7),
    ("incidence", 28, 7),
];
/// Normal fields, appended when the map carries normals.
const NORMAL_FIELDS: [(&str, u32, i32); 3] = [
    ("normal_x", 32, 7),
    ("normal_y", 36, 7),
    ("normal_z", 40, 7),
];
/// Point stride without and with normals.
const STRIDE: u32 = 32;
const STRIDE_WITH_NORMALS: u32 = 44;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_map::{assert_same_map, test_map};
    use fusemap_core::LabelledMap;

    #[test]
    fn round_trip_keeps_everything() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("map.mcap");
        let map = test_map(700);
        write_mcap(&f, &map, Some("[radar]\nname = \"rma\"\n")).unwrap();
        let back = read_mcap(&f).unwrap();
        assert_same_map(&map, &back);
        assert_eq!(map.radar_returns, back.radar_returns);
    }

    #[test]
    fn channels_schemas_metadata_and_attachment_are_present() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("map.mcap");
        write_mcap(&f, &test_map(20), Some("a = 1\n")).unwrap();
        let data = std::fs::read(&f).unwrap();
        let summary = mcap::read::Summary::read(&data).unwrap().unwrap();
        let mut topics: Vec<(String, String)> = summary
            .channels
            .values()
            .map(|c| (c.topic.clone(), c.schema.as_ref().unwrap().name.clone()))
            .collect();
        topics.sort();
        assert_eq!(
            topics,
            [
                ("/map/mesh".to_string(), "foxglove.SceneUpdate".to_string()),
                ("/map/points".into(), "foxglove.PointCloud".into()),
                ("/radar/scan_000".into(), "foxglove.PointCloud".into()),
                ("/tf".into(), "foxglove.FrameTransforms".into()),
                ("/trajectory/radar".into(), "foxglove.PosesInFrame".into()),
            ]
        );
        assert!(
            summary
                .chunk_indexes
                .iter()
                .all(|c| c.compression == "zstd")
        );
        let names: Vec<String> = summary
            .metadata_indexes
            .iter()
            .map(|m| m.name.clone())
            .collect();
        assert!(names.contains(&"materials".into()) && names.contains(&"fusemap".into()));
        let att = mcap::read::attachment(&data, &summary.attachment_indexes[0]).unwrap();
        assert_eq!(
            (att.name.as_str(), &att.data[..]),
            ("config.toml", &b"a = 1\n"[..])
        );
    }

    #[test]
    fn empty_map_round_trips() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("empty.mcap");
        write_mcap(&f, &LabelledMap::default(), None).unwrap();
        let back = read_mcap(&f).unwrap();
        assert!(back.points.is_empty());
    }

    #[test]
    fn corrupt_files_are_errors() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("map.mcap");
        write_mcap(&f, &test_map(300), None).unwrap();
        let good = std::fs::read(&f).unwrap();
        let bad = dir.path().join("bad.mcap");
        for (i, bytes) in [
            b"\x89MCAX0\r\n".to_vec(),
            good[..good.len() / 2].to_vec(),
            Vec::new(),
        ]
        .into_iter()
        .enumerate()
        {
            std::fs::write(&bad, bytes).unwrap();
            let e = read_mcap(&bad)
                .err()
                .map(|e| e.to_string())
                .unwrap_or_default();
            assert!(e.contains("bad.mcap"), "case {i}: {e}");
        }
        // A cut end is refused where the end magic should be.
        std::fs::write(&bad, &good[..good.len() - 3]).unwrap();
        let e = read_mcap(&bad).unwrap_err().to_string();
        let magic_at = good.len() - 3 - 8;
        assert!(
            e.contains(&format!("at byte {magic_at}")) && e.contains("end magic"),
            "{e}"
        );
        // A flipped byte anywhere must give an error or a valid map, never a panic.
        for k in 0..64 {
            let mut flipped = good.clone();
            let at = k * flipped.len() / 64;
            flipped[at] ^= 0x5a;
            std::fs::write(&bad, flipped).unwrap();
            if let Ok(map) = read_mcap(&bad) {
                map.validate("flipped").unwrap();
            }
        }
    }

    /// A summary channel whose topic claims 4 GiB is refused before the `mcap` crate sizes a
    /// string by it (it used to abort the process for want of memory).
    #[test]
    fn a_summary_length_past_its_record_is_an_error() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("map.mcap");
        write_mcap(&f, &test_map(30), None).unwrap();
        let mut data = std::fs::read(&f).unwrap();
        let n = data.len();
        let footer = n - 8 - 29;
        let start = u64::from_le_bytes(data[footer + 9..footer + 17].try_into().unwrap()) as usize;
        // The first channel record of the summary: opcode, length, id, schema id, topic.
        let mut at = start;
        while data[at] != 0x04 {
            let len = u64::from_le_bytes(data[at + 1..at + 9].try_into().unwrap()) as usize;
            at += 9 + len;
        }
        data[at + 13..at + 17].copy_from_slice(&u32::MAX.to_le_bytes());
        let bad = dir.path().join("topic.mcap");
        std::fs::write(&bad, &data).unwrap();
        let e = read_mcap(&bad).unwrap_err().to_string();
        assert!(
            e.contains("topic.mcap") && e.contains("summary") && e.contains("longer than"),
            "{e}"
        );
        let e = crate::inspect::inspect(&bad).unwrap_err().to_string();
        assert!(e.contains("topic.mcap"), "{e}");
    }
}
