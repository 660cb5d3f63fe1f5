//! What a map or cloud file holds, for `fusemap inspect`.

use crate::format::{MapFormat, map_from_cloud, read_cloud, read_map};
use crate::{IoError, Result};
use fusemap_core::labelled_map::bounds_of;
use std::fmt;
use std::path::Path;

/// A summary of one file.
#[derive(Debug, Clone, PartialEq)]
pub struct Inspection {
    pub format: MapFormat,
    pub points: usize,
    /// Attribute columns as `(name, type)`.
    pub attributes: Vec<(String, String)>,
    pub bounds: Option<([f32; 3], [f32; 3])>,
    /// `(id, name)` of each material (maps only).
    pub materials: Vec<(u16, String)>,
    /// Frame names (maps only).
    pub frames: Vec<String>,
    /// Trajectories and their pose counts (maps only).
    pub trajectories: Vec<(String, usize)>,
    /// Mesh triangles (maps only).
    pub triangles: usize,
    /// MCAP channels: `(topic, schema, messages)`.
    pub channels: Vec<(String, String, u64)>,
}

/// Reads a file and summarises it. The file is read as a map, so everything a map refuses
/// (non-finite positions, values out of range) is an error here too.
pub fn inspect(path: &Path) -> Result<Inspection> {
    let format = MapFormat::from_path(path)?;
    // One read: a cloud file keeps its own columns for the listing and is checked as a map.
    let (map, cloud) = match format {
        MapFormat::Ply | MapFormat::Pcd | MapFormat::KittiBin => {
            let cloud = read_cloud(path)?;
            (map_from_cloud(&cloud, path)?, cloud)
        }
        MapFormat::Glb | MapFormat::Mcap => {
            let map = read_map(path)?;
            let cloud = map.points.to_point_cloud(&map.meta.frame_id, 0);
            (map, cloud)
        }
    };
    let mut out = Inspection {
        format,
        points: cloud.len(),
        attributes: cloud
            .columns()
            .iter()
            .map(|(n, c)| (n.clone(), c.type_name().to_owned()))
            .collect(),
        bounds: bounds_of(cloud.positions()),
        materials: Vec::new(),
        frames: Vec::new(),
        trajectories: Vec::new(),
        triangles: 0,
        channels: Vec::new(),
    };
    if format.keeps_metadata() {
        out.materials = map
            .meta
            .materials
            .iter()
            .map(|m| (m.id, m.name.clone()))
            .collect();
        out.frames = map.meta.frames.names().map(str::to_owned).collect();
        out.trajectories = map
            .meta
            .trajectories
            .iter()
            .map(|(n, t)| (n.clone(), t.len()))
            .collect();
        out.triangles = map.mesh.as_ref().map_or(0, |m| m.triangles.len());
    }
    if format == MapFormat::Mcap {
        let data = crate::input_file::read_bytes(path)?;
        let summary_at = crate::mcap_file::records::check_summary(&data, path)?;
        let summary = mcap::read::Summary::read(&data)
            .map_err(|e| IoError::at(path, summary_at, format!("reading the summary: {e}")))?
            .ok_or_else(|| IoError::format(path, "no summary section"))?;
        let counts = summary
            .stats
            .as_ref()
            .map(|s| s.channel_message_counts.clone())
            .unwrap_or_default();
        let mut channels: Vec<_> = summary
            .channels
            .values()
            .map(|c| {
                let schema = c.schema.as_ref().map_or(String::new(), |s| s.name.clone());
                (
                    c.topic.clone(),
                    schema,
                    counts.get(&c.id).copied().unwrap_or(0),
                )
            })
            .collect();
        channels.sort();
        out.channels = channels;
    }
    Ok(out)
}

impl fmt::Display for Inspection {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "format:       {:?}", self.format)?;
        writeln!(f, "points:       {}", self.points)?;
        let attrs: Vec<String> = self
            .attributes
            .iter()
            .map(|(n, t)| format!("{n}:{t}"))
            .collect();
        writeln!(f, "attributes:   x y z {}", attrs.join(" "))?;
        match self.bounds {
            Some((lo, hi)) => writeln!(
                f,
                "bounds (m):   x [{:.3}, {:.3}]  y [{:.3}, {:.3}]  z [{:.3}, {:.3}]",
                lo[0], hi[0], lo[1], hi[1], lo[2], hi[2]
            )?,
            None => writeln!(f, "bounds (m):   none (no points)")?,
        }
        if self.format.keeps_metadata() {
            let mats: Vec<String> = self
                .materials
                .iter()
                .map(|(id, n)| format!("{id}={n}"))
                .collect();
            writeln!(f, "materials:    {}", mats.join(" "))?;
            writeln!(f, "frames:       {}", self.frames.join(" "))?;
            writeln!(f, "mesh:         {} triangles", self.triangles)?;
            for (name, n) in &self.trajectories {
                writeln!(f, "trajectory:   {name} ({n} poses)")?;
            }
        }
        for (topic, schema, n) in &self.channels {
            writeln!(f, "channel:      {topic} [{schema}] {n} messages")?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::format::write_map;
    use crate::test_map::test_map;

    #[test]
    fn mcap_inspection_lists_channels_and_materials() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("m.mcap");
        write_map(&f, &test_map(30), None).unwrap();
        let i = inspect(&f).unwrap();
        assert_eq!(i.points, 30);
        assert_eq!(i.triangles, 3);
        assert!(
            i.channels
                .iter()
                .any(|(t, s, n)| t == "/map/points" && s == "foxglove.PointCloud" && *n == 1)
        );
        let text = i.to_string();
        assert!(
            text.contains("2=metal") && text.contains("material:u16"),
            "{text}"
        );
    }
}
