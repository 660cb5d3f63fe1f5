//! Picks a codec from a file's extension, and moves maps between formats.

use crate::cloud_view::CloudView;
use crate::kitti::{read_velodyne, write_velodyne};
use crate::pcd::{PcdEncoding, read_pcd, write_pcd};
use crate::ply::{read_ply, write_ply};
use crate::{IoError, Result, glb, mcap_file};
use fusemap_core::labelled_map::MapMetadata;
use fusemap_core::{LabelledMap, MapPoints, PointCloud};
use std::path::Path;

/// The map and cloud formats fusemap reads and writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MapFormat {
    /// glTF 2.0 binary: points, mesh, frames, trajectories and all metadata.
    Glb,
    /// MCAP with Foxglove schemas: points, mesh, frames, trajectories and all metadata.
    Mcap,
    /// PLY: points and their columns only.
    Ply,
    /// PCD: points and their columns only.
    Pcd,
    /// A KITTI velodyne scan (`.bin`): x, y, z and reflectance as little-endian float32.
    KittiBin,
}

impl MapFormat {
    /// The format named by the file extension (case-insensitive).
    pub fn from_path(path: &Path) -> Result<Self> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("glb") => Ok(MapFormat::Glb),
            Some("mcap") => Ok(MapFormat::Mcap),
            Some("ply") => Ok(MapFormat::Ply),
            Some("pcd") => Ok(MapFormat::Pcd),
            Some("bin") => Ok(MapFormat::KittiBin),
            _ => Err(IoError::UnknownFormat {
                file: path.to_owned(),
                expected: ".glb, .mcap, .ply, .pcd, .bin (KITTI velodyne)".into(),
            }),
        }
    }

    /// True for formats that keep the whole map (mesh, frames, tables), not only points.
    pub fn keeps_metadata(self) -> bool {
        matches!(self, MapFormat::Glb | MapFormat::Mcap)
    }
}

/// Reads a point cloud file (PLY, PCD or KITTI `.bin`) as it is, with all its columns.
pub fn read_cloud(path: &Path) -> Result<PointCloud> {
    match MapFormat::from_path(path)? {
        MapFormat::Ply => read_ply(path),
        MapFormat::Pcd => read_pcd(path),
        MapFormat::KittiBin => read_velodyne(path),
        MapFormat::Glb | MapFormat::Mcap => {
            let map = read_map(path)?;
            Ok(map.points.to_point_cloud(&map.meta.frame_id, 0))
        }
    }
}

/// The columns of `cloud` that have no place in a map (reading it as one drops them), in the
/// cloud's order.
pub fn unmapped_columns(cloud: &PointCloud) -> Vec<String> {
    use fusemap_core::labelled_map::columns as c;
    let kept = [
        c::RED,
        c::GREEN,
        c::BLUE,
        c::MATERIAL,
        c::CONFIDENCE,
        c::INTENSITY,
        c::INCIDENCE,
        c::SENSOR,
    ];
    cloud
        .columns()
        .iter()
        .map(|(name, _)| name)
        .filter(|name| !kept.contains(&name.as_str()) && !c::NORMAL.contains(&name.as_str()))
        .cloned()
        .collect()
}

/// What a map written as `format` loses: a description for a warning, or none when the
/// format keeps the whole map.
pub fn lost_in(format: MapFormat) -> Option<&'static str> {
    match format {
        MapFormat::Glb | MapFormat::Mcap => None,
        MapFormat::Ply | MapFormat::Pcd => {
            Some("keeps points only: mesh, frames, trajectories and material names are not stored")
        }
        MapFormat::KittiBin => Some(
            "keeps positions only: colour, material, confidence, radar values, sensor, normals, \
             mesh and tables are not stored",
        ),
    }
}

/// A map from a bare cloud: its columns fill the map schema (see
/// [`MapPoints::from_point_cloud`]); material and sensor ids that the cloud uses get placeholder
/// table entries (`material_<id>`, `sensor_<id>`), since PLY and PCD carry no tables.
pub fn map_from_cloud(cloud: &PointCloud, path: &Path) -> Result<LabelledMap> {
    let source = path.display().to_string();
    let points =
        MapPoints::from_point_cloud(cloud, &source).map_err(|e| IoError::content(path, e))?;
    let mut meta = MapMetadata {
        frame_id: cloud.frame_id.clone(),
        ..MapMetadata::default()
    };
    meta.frames.add_root(&cloud.frame_id);
    let mut ids: Vec<u16> = points.material().to_vec();
    ids.sort_unstable();
    ids.dedup();
    for id in ids.into_iter().filter(|&id| id != 0) {
        let grey = (64 + (id as usize * 37) % 160) as u8;
        meta.materials
            .add(id, &format!("material_{id}"), [grey, grey, grey])
            .map_err(|e| IoError::content(path, e))?;
    }
    let mut sensors: Vec<u8> = points.sensor().to_vec();
    sensors.sort_unstable();
    sensors.dedup();
    for id in sensors.into_iter().filter(|&id| id != 0) {
        meta.sensors
            .add(id, &format!("sensor_{id}"), &cloud.frame_id)
            .map_err(|e| IoError::content(path, e))?;
    }
    LabelledMap::new(points, meta, &source).map_err(|e| IoError::content(path, e))
}

/// Reads any supported file as a labelled map.
pub fn read_map(path: &Path) -> Result<LabelledMap> {
    match MapFormat::from_path(path)? {
        MapFormat::Glb => glb::read_glb(path),
        MapFormat::Mcap => mcap_file::read_mcap(path),
        MapFormat::Ply => map_from_cloud(&read_ply(path)?, path),
        MapFormat::Pcd => map_from_cloud(&read_pcd(path)?, path),
        MapFormat::KittiBin => map_from_cloud(&read_velodyne(path)?, path),
    }
}

/// Writes a map in the format its extension names; `config` is attached to MCAP files.
/// PCD is written binary; a KITTI `.bin` holds positions only, its reflectance written 0 (a
/// map keeps no LiDAR reflectance; read back, a scan's reflectance is dropped the same way).
pub fn write_map(path: &Path, map: &LabelledMap, config: Option<&str>) -> Result<()> {
    let view = || {
        map.validate(&path.display().to_string())
            .map_err(|e| IoError::content(path, e))?;
        Ok::<_, IoError>(CloudView::of_map(&map.points, &map.meta.frame_id, 0))
    };
    match MapFormat::from_path(path)? {
        MapFormat::Glb => glb::write_glb(path, map),
        MapFormat::Mcap => mcap_file::write_mcap(path, map, config),
        MapFormat::Ply => write_ply(path, &view()?),
        MapFormat::Pcd => write_pcd(path, &view()?, PcdEncoding::Binary),
        MapFormat::KittiBin => {
            view()?;
            let positions = map.points.positions();
            write_velodyne(path, positions, &vec![0.0; positions.len()])
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_map::test_map;

    #[test]
    fn every_format_round_trips_the_points() {
        let dir = tempfile::tempdir().unwrap();
        let map = test_map(200);
        for ext in ["glb", "mcap", "ply", "pcd"] {
            let f = dir.path().join(format!("m.{ext}"));
            write_map(&f, &map, None).unwrap();
            let back = read_map(&f).unwrap();
            assert_eq!(back.points.len(), 200, "{ext}");
            for i in [0, 1, 199] {
                let (a, b) = (map.points.get(i).unwrap(), back.points.get(i).unwrap());
                assert_eq!(a.position, b.position, "{ext}");
                assert_eq!(
                    (a.rgb, a.material, a.sensor),
                    (b.rgb, b.material, b.sensor),
                    "{ext}"
                );
                assert_eq!(a.intensity.to_bits(), b.intensity.to_bits(), "{ext}");
                assert_eq!(a.normal, b.normal, "{ext}");
            }
            let f = MapFormat::from_path(&f).unwrap();
            assert_eq!(back.mesh.is_some(), f.keeps_metadata(), "{ext}");
        }
    }

    /// A KITTI scan keeps positions only: written from a map and read back, the positions
    /// are the same bits and the map's colours and radar intensities are gone; a scan's own
    /// reflectance is kept when it is read as a cloud.
    #[test]
    fn a_kitti_scan_keeps_the_positions() {
        let dir = tempfile::tempdir().unwrap();
        let map = test_map(50);
        let f = dir.path().join("000001.bin");
        write_map(&f, &map, None).unwrap();
        assert_eq!(std::fs::metadata(&f).unwrap().len(), 50 * 16);
        let back = read_map(&f).unwrap();
        assert_eq!(back.points.positions(), map.points.positions());
        assert!(back.points.intensity().iter().all(|v| v.is_nan()));
        let cloud = read_cloud(&f).unwrap();
        assert_eq!(cloud.frame_id, "velodyne");
        let r = cloud.column("reflectance").unwrap();
        assert_eq!(r.get_f64(0), Some(0.0));
        assert!(!MapFormat::KittiBin.keeps_metadata());
    }

    #[test]
    fn damaged_files_give_errors_or_valid_maps_never_panics() {
        let dir = tempfile::tempdir().unwrap();
        let map = test_map(120);
        for ext in ["glb", "mcap", "ply", "pcd", "bin"] {
            let good_path = dir.path().join(format!("good.{ext}"));
            write_map(&good_path, &map, None).unwrap();
            let good = std::fs::read(&good_path).unwrap();
            let bad = dir.path().join(format!("bad.{ext}"));
            let step = (good.len() / 97).max(1);
            for at in (0..good.len()).step_by(step) {
                for damaged in [good[..at].to_vec(), {
                    let mut v = good.clone();
                    v[at] ^= 0xa5;
                    v
                }] {
                    std::fs::write(&bad, damaged).unwrap();
                    match read_map(&bad) {
                        Ok(m) => m.validate("damaged").unwrap(),
                        Err(e) => assert!(e.to_string().contains("bad."), "{e}"),
                    }
                }
            }
        }
    }

    #[test]
    fn clouds_get_placeholder_tables_and_unknown_extensions_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("m.ply");
        write_map(&f, &test_map(10), None).unwrap();
        let back = read_map(&f).unwrap();
        assert_eq!(back.meta.materials.get(2).unwrap().name, "material_2");
        assert!(back.meta.sensors.get(1).is_some());
        let e = read_map(Path::new("cloud.las")).unwrap_err().to_string();
        assert!(e.contains("cloud.las") && e.contains(".glb"), "{e}");
    }
}
