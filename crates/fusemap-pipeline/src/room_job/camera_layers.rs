//! The camera layers of the map: colour from the RGB camera and material labels from the
//! multispectral classifier. Each station's image is projected onto the whole map through
//! `T_camera_map = (T_map_head T_head_camera)^-1`; the z-buffer of
//! [`fusemap_core::visibility`] keeps hidden points out, and a point seen from several
//! stations takes the last one's value.

use super::config::{CameraStageConfig, MaterialsConfig};
use super::stations::Stations;
use crate::classify_job::{ClassifySettings, classify_capture, read_capture, train_model};
use crate::{PipelineError, Result};
use fusemap_core::camera::CameraModel;
use fusemap_core::visibility::Visibility;
use fusemap_core::{MapPoints, Pose};
use fusemap_io::manifest::DatasetManifest;
use fusemap_lidar_camera::colourise::colourise;
use fusemap_multispectral::projection::label_points;
use serde::Serialize;
use std::path::Path;

/// What one camera layer did: for each station whose image was used, its number and how many
/// map points it gave a value.
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct LayerStats {
    pub per_station: Vec<(usize, usize)>,
}

/// The camera model of sensor `name`.
pub fn camera_model(root: &Path, m: &DatasetManifest, name: &str) -> Result<CameraModel> {
    let yaml = m
        .sensors
        .iter()
        .find(|s| s.name == name)
        .and_then(|s| s.intrinsics.as_ref())
        .ok_or_else(|| {
            PipelineError::Invalid(format!(
                "{}: sensor {name} is missing or has no intrinsics file",
                root.display()
            ))
        })?;
    Ok(fusemap_io::camera_yaml::read_camera_yaml(&root.join(yaml))?)
}

/// Colours `points` from every station's image of the camera in `cfg`.
pub fn colour_points(
    root: &Path,
    m: &DatasetManifest,
    stations: &Stations,
    points: &mut MapPoints,
    cfg: &CameraStageConfig,
    t_head_camera: &Pose,
) -> Result<LayerStats> {
    let camera = camera_model(root, m, &cfg.camera)?;
    let mut stats = LayerStats::default();
    for s in &stations.stations {
        let Some(rel) = m.captures[s.capture].files.get(&cfg.camera) else {
            continue;
        };
        let image = fusemap_io::png::read_png(&root.join(rel))?;
        let t_camera_map = (s.t_map_head * t_head_camera).inverse();
        let n = colourise(
            points,
            &t_camera_map,
            &camera,
            &image,
            Visibility::default(),
        )?;
        stats.per_station.push((s.station, n));
    }
    Ok(stats)
}

/// Trains the classifier on the captures named in `cfg` and labels `points` from every
/// station's multispectral capture.
pub fn label_materials(
    root: &Path,
    m: &DatasetManifest,
    stations: &Stations,
    points: &mut MapPoints,
    cfg: &MaterialsConfig,
    t_head_camera: &Pose,
) -> Result<LayerStats> {
    let settings = ClassifySettings::from_params(&cfg.params)?;
    let train: Vec<usize> = if cfg.train_captures.is_empty() {
        (0..m.captures.len())
            .filter(|&i| m.captures[i].files.contains_key("labelme"))
            .collect()
    } else {
        cfg.train_captures.clone()
    };
    let model = train_model(root, &train, &settings)?;
    let camera = camera_model(root, m, &cfg.camera)?;
    let mut stats = LayerStats::default();
    for s in &stations.stations {
        let entry = &m.captures[s.capture];
        if !entry.files.contains_key("multispectral_raw") {
            continue;
        }
        let capture = read_capture(root, m, entry, settings.demosaic)?;
        let (labels, _) = classify_capture(&model, &capture, &settings)?;
        let t_camera_map = (s.t_map_head * t_head_camera).inverse();
        let seen = label_points(
            points,
            &t_camera_map,
            &camera,
            &labels,
            Visibility::default(),
            cfg.max_incidence_deg,
        )?;
        stats.per_station.push((s.station, seen.labelled));
    }
    Ok(stats)
}
