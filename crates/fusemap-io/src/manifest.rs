//! The dataset manifest, `dataset.toml`: which sensors a recording has, their frames and
//! extrinsics (known, or an initial guess to refine), the files of each capture, and where the
//! ground truth lies. Simulated and real recordings use the same manifest.

use crate::atomic::{os_err, write_atomic};
use crate::{IoError, Result};
use fusemap_core::PoseRecord;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::io::Write;
use std::path::Path;

/// One sensor of the rig.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorEntry {
    pub name: String,
    /// `lidar`, `camera`, `multispectral` or `radar`.
    pub kind: String,
    /// The sensor's frame (cameras: OpenCV optical frame).
    pub frame: String,
    /// The frame its extrinsic is relative to (the sensor head).
    pub parent: String,
    /// Intrinsics file (OpenCV YAML for cameras), relative to the dataset.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub intrinsics: Option<String>,
    /// `T_parent_sensor` when it is known (the reference sensor).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub extrinsic: Option<PoseRecord>,
    /// A hand-measured `T_parent_sensor` to start calibration from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub initial_guess: Option<PoseRecord>,
    /// Band centres of a multispectral camera, nm.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bands_nm: Option<Vec<f64>>,
    /// Band width (FWHM), nm.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fwhm_nm: Option<f64>,
    /// The filter-array layout: band of each pixel of a cell, row-major.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mosaic: Option<Vec<u32>>,
}

/// What was recorded at one stop of the platform.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaptureEntry {
    pub station: usize,
    pub stamp_ns: u64,
    /// Turntable reading, degrees.
    #[serde(default)]
    pub turntable_deg: f64,
    /// Illuminant colour temperature, kelvin (multispectral captures).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub illuminant_k: Option<f64>,
    /// Files by role (`lidar`, `rgb`, `multispectral_raw`, `multispectral_dark`,
    /// `multispectral_white`, `labelme`), relative to the dataset.
    pub files: BTreeMap<String, String>,
}

/// A dataset's `dataset.toml`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DatasetManifest {
    pub name: String,
    /// The seed a simulated dataset was made with.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// The scene file it was made from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scene: Option<String>,
    pub generator: String,
    #[serde(default)]
    pub sensors: Vec<SensorEntry>,
    #[serde(default)]
    pub captures: Vec<CaptureEntry>,
    /// Other files by role (calibration measurements), relative to the dataset.
    #[serde(default)]
    pub files: BTreeMap<String, String>,
    /// Ground-truth files by role, relative to the dataset.
    #[serde(default)]
    pub truth: BTreeMap<String, String>,
}

impl DatasetManifest {
    /// Every file the manifest names, relative to the dataset.
    pub fn all_files(&self) -> Vec<&str> {
        let mut v: Vec<&str> = self
            .sensors
            .iter()
            .filter_map(|s| s.intrinsics.as_deref())
            .collect();
        v.extend(
            self.captures
                .iter()
                .flat_map(|c| c.files.values().map(String::as_str)),
        );
        v.extend(self.files.values().map(String::as_str));
        v.extend(self.truth.values().map(String::as_str));
        v.extend(self.scene.as_deref());
        v
    }
}

/// Reads `dataset.toml` (or a manifest at any path) and checks that every file it names exists
/// beside it.
pub fn read_manifest(path: &Path) -> Result<DatasetManifest> {
    let text = crate::input_file::read_text(path)?;
    let m: DatasetManifest =
        toml::from_str(&text).map_err(|e| IoError::format(path, e.to_string()))?;
    let dir = path.parent().unwrap_or(Path::new("."));
    if let Some(missing) = m.all_files().into_iter().find(|f| !dir.join(f).is_file()) {
        return Err(IoError::format(
            path,
            format!("names '{missing}', which is not in the dataset"),
        ));
    }
    Ok(m)
}

/// Writes a manifest (atomically).
pub fn write_manifest(path: &Path, m: &DatasetManifest) -> Result<()> {
    let text = toml::to_string(m).map_err(|e| IoError::format(path, e.to_string()))?;
    write_atomic(path, |w| w.write_all(text.as_bytes()).map_err(os_err(path)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_missing_files() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("scan.pcd"), b"x").unwrap();
        let m = DatasetManifest {
            name: "t".into(),
            seed: Some(3),
            scene: None,
            generator: "test".into(),
            sensors: vec![SensorEntry {
                name: "lidar".into(),
                kind: "lidar".into(),
                frame: "lidar".into(),
                parent: "head".into(),
                intrinsics: None,
                extrinsic: Some(PoseRecord {
                    translation: [0.0, 0.0, 0.1],
                    rotation_xyzw: [0.0, 0.0, 0.0, 1.0],
                }),
                initial_guess: None,
                bands_nm: None,
                fwhm_nm: None,
                mosaic: None,
            }],
            captures: vec![CaptureEntry {
                station: 0,
                stamp_ns: 5,
                turntable_deg: 0.0,
                illuminant_k: None,
                files: BTreeMap::from([("lidar".to_string(), "scan.pcd".to_string())]),
            }],
            files: BTreeMap::new(),
            truth: BTreeMap::new(),
        };
        let f = dir.path().join("dataset.toml");
        write_manifest(&f, &m).unwrap();
        assert_eq!(read_manifest(&f).unwrap(), m);
        std::fs::remove_file(dir.path().join("scan.pcd")).unwrap();
        assert!(
            read_manifest(&f)
                .unwrap_err()
                .to_string()
                .contains("scan.pcd")
        );
    }
}
