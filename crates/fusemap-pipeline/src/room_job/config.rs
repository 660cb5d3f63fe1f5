//! The room-model job's configuration (`pipeline.toml`): one table a stage, each with the
//! plug-in it runs and that plug-in's parameters. Every key has a default that works on the
//! bundled `room-small` dataset, so an empty file (or none) is a valid configuration; unknown
//! keys are refused, naming the key, so a misspelt setting never passes silently.
//! `fusemap run --print-config` prints the effective configuration, and every run stores it
//! in the map's provenance.

use crate::assembly::outlier_filter::OutlierSettings;
use crate::assembly::planar_mesh::MeshSettings;
use crate::assembly::plane_segments::PlaneSettings;
use crate::{PipelineError, Result};
use fusemap_multispectral::projection::MAX_INCIDENCE_DEG;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The whole configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct RunConfig {
    pub register: RegisterConfig,
    pub voxel_filter: VoxelConfig,
    pub outliers: OutlierSettings,
    pub normals: NormalsConfig,
    pub colour: CameraStageConfig,
    pub materials: MaterialsConfig,
    pub mesh: MeshConfig,
    pub radar: RadarConfig,
    pub identify: IdentifyConfig,
}

/// Material identification by scattering-curve matching.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct IdentifyConfig {
    /// A curve library (`scattering_library.json`, as every run writes); none: no matching.
    pub library: Option<std::path::PathBuf>,
}

/// The mesh: planar regions grown on the normals, each triangulated in its plane.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct MeshConfig {
    pub planes: PlaneSettings,
    pub triangles: MeshSettings,
}

/// Station registration: each station's LiDAR scan, placed by the dataset's station pose,
/// refined by point-to-plane ICP onto the stations before it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RegisterConfig {
    /// `false`: the dataset's station poses as they are.
    pub refine: bool,
    /// Voxel of the clouds ICP pairs, metres.
    pub voxel_m: f64,
    pub max_correspondence_m: f64,
    pub max_iterations: usize,
    /// Least share of a station's points that must overlap the stations before it for its
    /// refined pose to be kept.
    pub min_fitness: f64,
    /// Least relative fall of the pairs' RMS distance for a refined pose to be kept.
    pub min_improvement: f64,
}

impl Default for RegisterConfig {
    fn default() -> Self {
        RegisterConfig {
            refine: true,
            voxel_m: 0.04,
            max_correspondence_m: 0.1,
            max_iterations: 50,
            min_fitness: 0.3,
            min_improvement: 0.1,
        }
    }
}

/// The voxel-grid filter of the merged cloud.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VoxelConfig {
    pub voxel_m: f64,
}

impl Default for VoxelConfig {
    fn default() -> Self {
        VoxelConfig { voxel_m: 0.01 }
    }
}

/// Normal estimation, and the projection of points onto their local planes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NormalsConfig {
    /// Neighbours of each point's plane fit.
    pub k: usize,
    /// The fit takes every point within this radius, metres, when the `k` nearest lie closer
    /// (dense clouds).
    pub min_radius_m: f64,
    /// Move each point onto its neighbours' plane (first-order moving least squares).
    pub project: bool,
    /// Only points whose neighbourhood is this flat are moved (surface variation
    /// `lambda_0 / sum lambda`, at most 1/3). The default, 1, moves every point: under the
    /// LiDAR's 2 cm range noise a 60-point neighbourhood on a wall already scores 0.1-0.2,
    /// about what an edge scores, so a lower limit keeps noise in as much as it keeps edges.
    pub max_curvature: f64,
}

impl Default for NormalsConfig {
    fn default() -> Self {
        NormalsConfig {
            k: 60,
            min_radius_m: 0.06,
            project: true,
            max_curvature: 1.0,
        }
    }
}

/// Where a camera's extrinsic comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ExtrinsicSource {
    /// The LiDAR-camera calibration stage (edge features, seed 002 section 5.1).
    Calibrate,
    /// The dataset's extrinsic, or its initial guess.
    Dataset,
}

/// Colour from the RGB camera.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CameraStageConfig {
    /// The camera's sensor name in the dataset.
    pub camera: String,
    pub extrinsic: ExtrinsicSource,
}

impl Default for CameraStageConfig {
    fn default() -> Self {
        CameraStageConfig {
            camera: "rgb".into(),
            extrinsic: ExtrinsicSource::Calibrate,
        }
    }
}

/// Material labels from the multispectral classifier.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MaterialsConfig {
    /// The multispectral camera's sensor name.
    pub camera: String,
    /// Its extrinsic: the edge calibration runs on the camera's pseudo-panchromatic image.
    pub extrinsic: ExtrinsicSource,
    /// The captures whose LabelMe polygons train the random forest (empty: every capture with
    /// a LabelMe file).
    pub train_captures: Vec<usize>,
    /// A point whose normal is further than this from the camera's line of sight, degrees,
    /// takes no label from that view (seen that obliquely, its spectrum is dim and its
    /// footprint long; 90 labels every view).
    pub max_incidence_deg: f64,
    /// The classifier's settings, as for `fusemap classify train --params`.
    pub params: toml::Table,
}

impl Default for MaterialsConfig {
    fn default() -> Self {
        MaterialsConfig {
            camera: "multispectral".into(),
            extrinsic: ExtrinsicSource::Calibrate,
            train_captures: Vec::new(),
            max_incidence_deg: MAX_INCIDENCE_DEG,
            params: toml::Table::new(),
        }
    }
}

/// The radar layer: imaging, radar points, their attachment to the map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RadarConfig {
    /// The imager's registry name (`backprojection`, `rma`, `range-azimuth`, `cs-amp`).
    pub imager: String,
    /// The imager's parameters, as for `fusemap radar image --params`.
    pub params: toml::Table,
    /// Voxel of the radar image, metres (coarsened when the map would need more than 4 M).
    pub voxel_m: f64,
    /// Map points farther from the radar are not imaged, metres.
    pub max_range_m: f64,
    /// Full cone angle of the radar's beam about its boresight (`+x` of the radar frame),
    /// degrees: map points outside it are neither imaged nor given a return by that scan (what
    /// an image shows there is sidelobes of what the beam does light). 120 for the cascade's
    /// patch antennas (about +-60 degrees).
    pub fov_deg: f64,
    /// Voxels this far below the map's strongest return are dropped, dB.
    pub dynamic_range_db: f64,
    /// A map point takes the strongest radar point within this distance, metres.
    pub attach_radius_m: f64,
    /// Width of the scattering curves' incidence-angle bins, degrees.
    pub curve_bin_deg: f64,
    /// The curves take samples only from points with no other material within this distance,
    /// metres: about the radar image's coarsest resolution at the scan distance (`lambda R / 2 L`:
    /// with a 4 cm stage scan and the array's own height, L about 5 cm, some 14 cm in elevation
    /// at 3.5 m), so that a bright
    /// neighbour's spill and the labels' edge stay out of a material's curve.
    pub curve_guard_m: f64,
    /// The curves are compared with a library and summarised (level at normal incidence,
    /// fall-off) over bins up to this incidence angle, degrees. Seed 002 collects its library
    /// over 0-30 degrees from two radar positions; towards grazing angles few map points face
    /// the radar and the bins hold mostly sidelobes of brighter neighbours.
    pub curve_max_incidence_deg: f64,
}

impl Default for RadarConfig {
    fn default() -> Self {
        RadarConfig {
            imager: "backprojection".into(),
            params: toml::Table::new(),
            voxel_m: 0.04,
            max_range_m: 6.0,
            fov_deg: 120.0,
            dynamic_range_db: 50.0,
            attach_radius_m: 0.04,
            curve_bin_deg: 5.0,
            curve_guard_m: 0.15,
            curve_max_incidence_deg: 30.0,
        }
    }
}

impl RunConfig {
    /// Parses a configuration and checks its numbers ([`RunConfig::check_numbers`]); `source`
    /// names it in errors.
    pub fn parse(text: &str, source: &str) -> Result<Self> {
        let c: RunConfig =
            toml::from_str(text).map_err(|e| PipelineError::Invalid(format!("{source}: {e}")))?;
        c.check_numbers()
            .map_err(|e| PipelineError::Invalid(format!("{source}: {e}")))?;
        Ok(c)
    }

    /// Every number of the stages' own settings is a size, a count, an angle or a ratio:
    /// finite, not negative, and above zero except the thresholds that may be off at 0
    /// ([`MAY_BE_ZERO`]); angles (`_deg`) at most 360. The plug-ins' `params` tables are
    /// checked by the plug-ins. A value out of range is an error naming its key, never
    /// clamped.
    pub fn check_numbers(&self) -> std::result::Result<(), String> {
        let value = toml::Value::try_from(self).map_err(|e| e.to_string())?;
        check_table(&value, "")
    }

    /// Reads the configuration file at `path`.
    pub fn read(path: &Path) -> Result<Self> {
        let text = fusemap_io::input_file::read_text(path)?;
        Self::parse(&text, &path.display().to_string())
    }

    /// The configuration as TOML, every key written out.
    pub fn to_toml(&self) -> Result<String> {
        toml::to_string_pretty(self).map_err(|e| PipelineError::Invalid(e.to_string()))
    }
}

/// Settings for which 0 means "no threshold".
const MAY_BE_ZERO: [&str; 3] = ["min_fitness", "min_improvement", "curve_guard_m"];

fn check_table(v: &toml::Value, at: &str) -> std::result::Result<(), String> {
    let unit = |key: &str| match key.rsplit('_').next() {
        Some("m") => " m",
        Some("deg") => " deg",
        Some("db") => " dB",
        _ => "",
    };
    match v {
        toml::Value::Table(t) => {
            for (k, v) in t {
                if k == "params" {
                    continue;
                }
                let path = if at.is_empty() {
                    k.clone()
                } else {
                    format!("{at}.{k}")
                };
                check_table(v, &path)?;
            }
            Ok(())
        }
        toml::Value::Float(x) => {
            let key = at.rsplit('.').next().unwrap_or(at);
            let u = unit(key);
            if !x.is_finite() {
                Err(format!("{at} = {x}: must be a finite number{u}"))
            } else if *x < 0.0 || (*x == 0.0 && !MAY_BE_ZERO.contains(&key)) {
                Err(format!(
                    "{at} = {x}{u}: must be {}",
                    if MAY_BE_ZERO.contains(&key) {
                        ">= 0"
                    } else {
                        "> 0"
                    }
                ))
            } else if key.ends_with("_deg") && *x > 360.0 {
                Err(format!("{at} = {x} deg: an angle of at most 360 deg"))
            } else {
                Ok(())
            }
        }
        _ => Ok(()),
    }
}
