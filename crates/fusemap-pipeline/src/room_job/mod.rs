//! The room-model job behind `fusemap run` and `fusemap demo` (seed 002, section 3.2): from
//! one dataset, the LiDAR stations are registered into one map frame, filtered and given
//! normals, coloured from the RGB camera and labelled by the multispectral classifier; the map
//! is written as glTF, MCAP and PLY with `metrics.json`. Each stage reports to a progress
//! callback with its time; all outputs appear together once every stage has succeeded.

pub mod camera_layers;
pub mod config;
pub mod curve_library;
pub mod curve_shape;
pub mod radar_layer;
pub mod report;
pub mod scattering;
pub mod stations;
pub mod top_view;
pub mod truth_check;

use crate::assembly::material_areas::material_areas;
use crate::assembly::material_interior::material_interior;
use crate::assembly::neighbours::Neighbours;
use crate::assembly::normals::estimate_normals;
use crate::assembly::outlier_filter::remove_outliers;
use crate::assembly::planar_mesh::planar_mesh;
use crate::assembly::plane_segments::{adopt_plane_normals, segment_planes};
use crate::assembly::station_registration::{RegistrationSettings, StationFit, register_stations};
use crate::assembly::voxel_filter::voxel_filter;
use crate::classify_job::Materials;
use crate::lidar_camera_job::{LidarCameraJob, calibrate_lidar_camera};
use crate::outputs::Output;
use crate::staging::Staging;
use crate::{PipelineError, Result};
use camera_layers::{LayerStats, colour_points, label_materials};
use config::{ExtrinsicSource, RunConfig};
use curve_library::{CurveLibrary, Identification, LibraryCurve};
use curve_shape::{CurveShape, curve_shape};
use fusemap_core::labelled_map::MapMetadata;
use fusemap_core::{LabelledMap, MapPoints, Pose, Provenance, Trajectory};
use fusemap_io::manifest::{DatasetManifest, read_manifest};
use radar_layer::{RadarStats, attach_radar, radar_extrinsic, radar_imager};
use serde::Serialize;
use stations::{Stations, load_stations};
use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;
use truth_check::Truth;

/// The stages in the order they run, each with the crate and algorithm behind it (recorded in
/// the map's provenance; fusemap's crates share one version, the pipeline's).
pub const STAGES: [(&str, &str); 12] = [
    ("load", "fusemap-io: dataset manifest, PCD"),
    (
        "register stations",
        "fusemap-radar-odometry: point-to-plane ICP",
    ),
    ("voxel filter", "fusemap-pipeline: voxel centroids"),
    (
        "outlier removal",
        "fusemap-pipeline: statistical outlier removal",
    ),
    ("normals", "fusemap-pipeline: PCA normals, plane projection"),
    (
        "colour",
        "fusemap-lidar-camera: edge calibration, colourise",
    ),
    (
        "materials",
        "fusemap-lidar-camera: edge calibration; fusemap-multispectral: reflectance, demosaic, random forest",
    ),
    ("mesh", "fusemap-pipeline: region growing, spade Delaunay"),
    ("radar", "fusemap-radar-imager"),
    ("scattering curves", "fusemap-pipeline: incidence bins"),
    ("truth check", "fusemap-sim: scene geometry"),
    ("write outputs", "fusemap-io: glTF, MCAP, PLY"),
];

/// What the runner tells its caller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Event<'a> {
    /// Stage `index` of [`STAGES`] starts.
    Started { index: usize, name: &'a str },
    /// A stage was left out, with the reason.
    Skipped { name: &'a str, reason: &'a str },
    /// A stage finished after `seconds`.
    Finished { name: &'a str, seconds: f64 },
}

/// One stage's time.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StageTime {
    pub stage: String,
    pub seconds: f64,
}

/// Point counts through the geometric stages.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct PointCounts {
    pub raw: usize,
    pub after_voxel_filter: usize,
    pub after_outlier_removal: usize,
}

/// The map against the dataset's truth.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TruthMetrics {
    /// RMS distance of the raw merged scans and of the final map points to the true surfaces.
    pub rms_surface_distance_raw_m: Option<f64>,
    pub rms_surface_distance_m: Option<f64>,
    /// Points with a material label, and the share of them whose label is the true one.
    pub labelled_points: usize,
    pub label_accuracy: Option<f64>,
    /// Labelled points by true material (rows) and label (columns), material ids.
    pub confusion: BTreeMap<u16, BTreeMap<u16, usize>>,
    /// The labelled part of the mesh's area per true material (the areas per label are in
    /// `mesh`).
    pub true_area_m2: BTreeMap<String, f64>,
}

/// The mesh and its material area table (seed 002, Table 3).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeshStats {
    pub planes: usize,
    pub points_in_planes: usize,
    pub vertices: usize,
    pub triangles: usize,
    pub area_m2: f64,
    pub area_per_material_m2: BTreeMap<String, f64>,
}

/// Everything a run measured; written as `metrics.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RoomMetrics {
    pub dataset: String,
    /// Points in the map.
    pub point_count: usize,
    pub stations: usize,
    pub registration: Vec<StationFit>,
    pub points: PointCounts,
    pub colour: Option<LayerStats>,
    pub materials: Option<LayerStats>,
    pub radar: Option<RadarStats>,
    pub mesh: MeshStats,
    /// Each material's curve: its level at normal incidence and its fall-off, over the bins
    /// up to `curve_max_incidence_deg`.
    pub curve_shapes: Vec<CurveShape>,
    pub curve_max_incidence_deg: f64,
    /// Each material's curve matched against the configured library over the same bins.
    pub identification: BTreeMap<String, Identification>,
    pub points_per_material: BTreeMap<String, usize>,
    pub truth: Option<TruthMetrics>,
    pub stages: Vec<StageTime>,
    pub skipped: Vec<String>,
    /// What did not go as configured but still gave a result (a calibration that fell back to
    /// the dataset's extrinsic).
    pub warnings: Vec<String>,
    pub outputs: Vec<Output>,
    pub total_seconds: f64,
}

/// The sensor ids of the map's `sensor` column.
const LIDAR_SENSOR: u8 = 1;

/// Times stages and reports them.
struct Stages<'f> {
    progress: &'f mut dyn FnMut(Event),
    times: Vec<StageTime>,
    skipped: Vec<String>,
    provenance: Vec<Provenance>,
}

/// Now, nanoseconds since the Unix epoch.
fn unix_ns() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos() as u64)
}

impl Stages<'_> {
    fn run<T>(&mut self, name: &str, f: impl FnOnce() -> Result<T>) -> Result<T> {
        let index = STAGES
            .iter()
            .position(|s| s.0 == name)
            .unwrap_or(STAGES.len());
        (self.progress)(Event::Started { index, name });
        let started_unix_ns = unix_ns();
        let t = Instant::now();
        let value = f()?;
        let seconds = t.elapsed().as_secs_f64();
        (self.progress)(Event::Finished { name, seconds });
        let plug_in = STAGES.get(index).map_or("", |p| p.1);
        self.provenance.push(Provenance {
            name: format!("{name} ({plug_in})"),
            version: env!("CARGO_PKG_VERSION").into(),
            parameters: String::new(),
            started_unix_ns,
            duration_s: seconds,
        });
        self.times.push(StageTime {
            stage: name.into(),
            seconds,
        });
        Ok(value)
    }

    fn skip(&mut self, name: &str, reason: &str) {
        tracing::warn!("{name} skipped: {reason}");
        (self.progress)(Event::Skipped { name, reason });
        self.skipped.push(format!("{name}: {reason}"));
    }
}

/// `T_head_sensor` of a camera: from the LiDAR-camera calibration (staged under
/// `calibration/`) or the dataset; `None` when the dataset has no such sensor. A calibration
/// whose fit fails (its edges do not fix the extrinsic) falls back to the dataset's extrinsic
/// with a line in `warnings`; a file that does not read still aborts.
fn camera_extrinsic(
    root: &Path,
    m: &DatasetManifest,
    stations: &Stations,
    camera: &str,
    source: ExtrinsicSource,
    staging: &Staging,
    warnings: &mut Vec<String>,
) -> Result<Option<Pose>> {
    let Some(sensor) = m.sensors.iter().find(|s| s.name == camera) else {
        return Ok(None);
    };
    let dataset = sensor
        .extrinsic
        .or(sensor.initial_guess)
        .and_then(|r| r.to_pose());
    if source == ExtrinsicSource::Dataset {
        return Ok(dataset);
    }
    let job = LidarCameraJob {
        camera: camera.into(),
        ..LidarCameraJob::default()
    };
    let out = staging.path(&format!("calibration/lidar-{camera}"));
    match calibrate_lidar_camera(root, &job, &out) {
        // A fit its own checks do not trust (an axis left unfixed, a result further from the
        // edges or, with a truth, from the check points' pixels than the start) is not used
        // where the dataset has an extrinsic to fall back on.
        Ok(fit) if !fit.warnings.is_empty() && dataset.is_some() => {
            let note = format!(
                "{camera}: the LiDAR-camera calibration failed its checks ({}); the dataset's \
                 extrinsic is used",
                fit.warnings.join("; ")
            );
            tracing::warn!("{note}");
            warnings.push(note);
            Ok(dataset)
        }
        Ok(fit) => {
            let t_camera_lidar = fit.refined.to_pose().ok_or_else(|| {
                PipelineError::Invalid(format!("{camera}: the calibration gave no pose"))
            })?;
            Ok(Some(stations.t_head_lidar * t_camera_lidar.inverse()))
        }
        Err(e @ (PipelineError::Core(_) | PipelineError::Invalid(_))) if dataset.is_some() => {
            let note = format!(
                "{camera}: the LiDAR-camera calibration failed ({e}); the dataset's extrinsic is used"
            );
            tracing::warn!("{note}");
            warnings.push(note);
            Ok(dataset)
        }
        Err(e) => Err(e),
    }
}

/// Runs the job on the dataset at `root` with `config`, writing into `out`.
pub fn run_room(
    root: &Path,
    config: &RunConfig,
    out: &Path,
    mut progress: impl FnMut(Event),
) -> Result<RoomMetrics> {
    run_room_reporting_to(root, config, out, &mut progress)
}

/// [`run_room`] with its callback behind a pointer, so that the job is compiled once, here,
/// rather than once per caller's closure in the caller's crate (where a debug build would
/// run the whole job unoptimised).
fn run_room_reporting_to(
    root: &Path,
    config: &RunConfig,
    out: &Path,
    progress: &mut dyn FnMut(Event),
) -> Result<RoomMetrics> {
    let started = Instant::now();
    // Built before any work (and before the output folder is touched): an unknown imager or a
    // bad parameter is refused at once.
    let imager = radar_imager(&config.radar)?;
    let staging = Staging::new(out, "run")?;
    let mut stages = Stages {
        progress,
        times: Vec::new(),
        skipped: Vec::new(),
        provenance: Vec::new(),
    };
    let started_unix_ns = unix_ns();
    let (m, mut stations, library) = stages.run("load", || {
        let m = read_manifest(&root.join("dataset.toml"))?;
        let stations = load_stations(root, &m)?;
        let library = match &config.identify.library {
            Some(path) => Some(CurveLibrary::read(path)?),
            None => None,
        };
        Ok((m, stations, library))
    })?;
    let registration = stages.run("register stations", || {
        if !config.register.refine {
            return Ok(Vec::new());
        }
        let scans: Vec<&[[f32; 3]]> = stations.stations.iter().map(|s| &s.points[..]).collect();
        let mut poses: Vec<Pose> = (0..scans.len()).map(|k| stations.t_map_lidar(k)).collect();
        let settings = RegistrationSettings {
            voxel_m: config.register.voxel_m,
            max_correspondence_m: config.register.max_correspondence_m,
            max_iterations: config.register.max_iterations,
            min_fitness: config.register.min_fitness,
            min_improvement: config.register.min_improvement,
        };
        let fits = register_stations(&scans, &mut poses, &settings)?;
        let t_lidar_head = stations.t_head_lidar.inverse();
        for (s, p) in stations.stations.iter_mut().zip(&poses) {
            s.t_map_head = p * t_lidar_head;
        }
        Ok(fits)
    })?;
    let (raw, raw_station) = stations.merged();
    if raw.is_empty() {
        return Err(PipelineError::Invalid(format!(
            "{}: the lidar scans hold no points",
            root.display()
        )));
    }
    let mut counts = PointCounts {
        raw: raw.len(),
        ..PointCounts::default()
    };
    let (positions, station) = stages.run("voxel filter", || {
        let v = voxel_filter(&raw, config.voxel_filter.voxel_m, "the merged scans")?;
        let station: Vec<u8> = v.representative.iter().map(|&i| raw_station[i]).collect();
        Ok((v.centroids, station))
    })?;
    counts.after_voxel_filter = positions.len();
    let (positions, station) = stages.run("outlier removal", || {
        let cloud = Neighbours::new(&positions, "the filtered map")?;
        let kept = remove_outliers(&cloud, &config.outliers, "the filtered map")?;
        Ok((
            kept.indices
                .iter()
                .map(|&i| positions[i])
                .collect::<Vec<_>>(),
            kept.indices.iter().map(|&i| station[i]).collect::<Vec<_>>(),
        ))
    })?;
    counts.after_outlier_removal = positions.len();
    let origin_of = |k: u8| stations.t_map_lidar(usize::from(k)).translation.vector;
    let (mut points, normals) = stages.run("normals", || {
        let cloud = Neighbours::new(&positions, "the map")?;
        let normals = estimate_normals(
            &cloud,
            config.normals.k,
            config.normals.min_radius_m as f32,
            |i| origin_of(station[i]).map(|v| v as f32).into(),
        );
        let n = positions.len();
        let c = &config.normals;
        let moved: Vec<[f32; 3]> = positions
            .iter()
            .zip(&normals)
            .map(|(p, n)| {
                if c.project && f64::from(n.curvature) <= c.max_curvature {
                    n.project(*p)
                } else {
                    *p
                }
            })
            .collect();
        let points = MapPoints::from_columns(
            moved,
            vec![[128; 3]; n],
            vec![0; n],
            vec![0.0; n],
            vec![f32::NAN; n],
            vec![f32::NAN; n],
            vec![LIDAR_SENSOR; n],
            Some(normals.iter().map(|n| n.normal).collect()),
            "the map",
        )?;
        Ok((points, normals))
    })?;
    let has_sensor = |name: &str| m.sensors.iter().any(|s| s.name == name);
    // The camera's extrinsic (calibrated or the dataset's); the dataset's sensor is checked
    // before the stage starts.
    let mut warnings = Vec::new();
    let mut extrinsic = |camera: &str, source| {
        camera_extrinsic(root, &m, &stations, camera, source, &staging, &mut warnings)?.ok_or_else(
            || PipelineError::Invalid(format!("sensor {camera} has no usable extrinsic")),
        )
    };
    let cc = &config.colour;
    let colour = if has_sensor(&cc.camera) {
        Some(stages.run("colour", || {
            let t = extrinsic(&cc.camera, cc.extrinsic)?;
            colour_points(root, &m, &stations, &mut points, cc, &t)
        })?)
    } else {
        stages.skip(
            "colour",
            &format!("the dataset has no camera {}", cc.camera),
        );
        None
    };
    // The material table, when the dataset names one (a named file that does not read is an
    // error); the map's metadata starts from it.
    let names_materials = m.truth.contains_key("materials") || m.files.contains_key("materials");
    let materials_table = if names_materials {
        Some(Materials::read(root, &m)?)
    } else {
        None
    };
    let mut meta = MapMetadata::default();
    for (id, name, colour) in materials_table.iter().flat_map(|t| &t.0) {
        meta.materials.add(*id, name, *colour)?;
    }
    let name_of = |id: u16| {
        meta.materials
            .get(id)
            .map_or_else(|| id.to_string(), |m| m.name.clone())
    };
    let ms = &config.materials;
    let materials = match (has_sensor(&ms.camera), &materials_table) {
        (true, Some(_)) => Some(stages.run("materials", || {
            let t = extrinsic(&ms.camera, ms.extrinsic)?;
            label_materials(root, &m, &stations, &mut points, ms, &t)
        })?),
        (false, _) => {
            stages.skip(
                "materials",
                &format!("the dataset has no camera {}", ms.camera),
            );
            None
        }
        (_, None) => {
            stages.skip("materials", "the dataset names no materials.csv");
            None
        }
    };
    let (mesh, vertex_points, mesh_stats) = stages.run("mesh", || {
        let cloud = Neighbours::new(points.positions(), "the map")?;
        let regions = segment_planes(&cloud, &normals, &config.mesh.planes);
        let (mesh, vertex_points) = planar_mesh(
            points.positions(),
            points.material(),
            &regions,
            &config.mesh.triangles,
        );
        let areas = material_areas(&mesh);
        let stats = MeshStats {
            planes: regions.len(),
            points_in_planes: regions.iter().map(|r| r.points.len()).sum(),
            vertices: mesh.vertices.len(),
            triangles: mesh.triangles.len(),
            area_m2: areas.values().sum(),
            area_per_material_m2: areas.iter().map(|(&id, &a)| (name_of(id), a)).collect(),
        };
        if let Some(n) = points.normals_mut() {
            adopt_plane_normals(&regions, n);
        }
        Ok((mesh, vertex_points, stats))
    })?;
    let has_scans = m
        .captures
        .iter()
        .any(|c| c.files.keys().any(|k| k.starts_with("radar_scan_")));
    let radar = match radar_extrinsic(&m) {
        Some(t) if has_scans => Some(stages.run("radar", || {
            attach_radar(
                root,
                &m,
                &stations,
                &mut points,
                &config.radar,
                imager.as_ref(),
                &t,
                &staging.path("plots"),
            )
        })?),
        Some(_) => {
            stages.skip("radar", "the dataset has no radar scan");
            None
        }
        None => {
            stages.skip("radar", "the dataset has no radar sensor with an extrinsic");
            None
        }
    };
    let (radar, samples, radar_returns) = match radar {
        Some(layer) => {
            warnings.extend(layer.stats.warnings.iter().cloned());
            (Some(layer.stats), layer.samples, layer.returns)
        }
        None => (None, Vec::new(), Vec::new()),
    };
    let curves = if samples.is_empty() {
        stages.skip("scattering curves", "no radar returns on the map");
        Vec::new()
    } else {
        stages.run("scattering curves", || {
            let guard = config.radar.curve_guard_m as f32;
            let interior = material_interior(points.positions(), points.material(), guard)?;
            scattering::scattering_curves(
                &samples,
                points.material(),
                &interior,
                config.radar.curve_bin_deg,
            )
        })?
    };
    let truth = stages.run("truth check", || {
        let first = stations.stations[0].stamp_ns;
        let Some(truth) = Truth::of_dataset(root, &m, first)? else {
            return Ok(None);
        };
        let true_material = truth.materials(points.positions(), |i| origin_of(station[i]).into());
        let labelled: Vec<usize> = (0..points.len())
            .filter(|&i| points.material()[i] != 0)
            .collect();
        let correct = labelled
            .iter()
            .filter(|&&i| points.material()[i] == true_material[i])
            .count();
        let mut confusion: BTreeMap<u16, BTreeMap<u16, usize>> = BTreeMap::new();
        for &i in &labelled {
            *confusion
                .entry(true_material[i])
                .or_default()
                .entry(points.material()[i])
                .or_insert(0) += 1;
        }
        // The labelled part of the mesh by true material: each labelled vertex takes its map
        // point's true material (unlabelled ones stay unknown, as the camera never saw them).
        let mut true_mesh = mesh.clone();
        true_mesh.material = vertex_points
            .iter()
            .zip(&mesh.material)
            .map(|(&i, &label)| if label == 0 { 0 } else { true_material[i] })
            .collect();
        let true_areas = material_areas(&true_mesh);
        Ok(Some(TruthMetrics {
            true_area_m2: true_areas
                .iter()
                .map(|(&id, &a)| (name_of(id), a))
                .collect(),
            rms_surface_distance_raw_m: truth.rms_surface_distance(&raw),
            rms_surface_distance_m: truth.rms_surface_distance(points.positions()),
            labelled_points: labelled.len(),
            label_accuracy: (!labelled.is_empty()).then(|| correct as f64 / labelled.len() as f64),
            confusion,
        }))
    })?;
    let run_library = CurveLibrary {
        curves: curves
            .iter()
            .map(|c| LibraryCurve::of(&name_of(c.material), c))
            .collect(),
    };
    let mut per_material = BTreeMap::new();
    for &id in points.material() {
        *per_material.entry(name_of(id)).or_insert(0) += 1;
    }
    // The sensor's frame is its first station; every station has its own head and LiDAR frames.
    meta.frames
        .add_static("map", "lidar", stations.t_map_lidar(0))?;
    meta.sensors.add(LIDAR_SENSOR, "lidar", "lidar")?;
    let mut lidar_path = Trajectory::new();
    for (k, s) in stations.stations.iter().enumerate() {
        let frame = format!("head_{:03}", s.station);
        meta.frames.add_static("map", &frame, s.t_map_head)?;
        meta.frames.add_static(
            &frame,
            &format!("lidar_{:03}", s.station),
            stations.t_head_lidar,
        )?;
        lidar_path.push(s.stamp_ns, stations.t_map_lidar(k))?;
    }
    meta.trajectories
        .insert("lidar_stations".into(), lidar_path);
    meta.scattering = curves;
    let config_text = config.to_toml()?;
    meta.provenance.push(Provenance {
        name: "fusemap run".into(),
        version: env!("CARGO_PKG_VERSION").into(),
        parameters: config_text.clone(),
        started_unix_ns,
        duration_s: started.elapsed().as_secs_f64(),
    });
    meta.provenance.append(&mut stages.provenance);
    let max_incidence = config.radar.curve_max_incidence_deg.to_radians();
    let curve_shapes = run_library
        .curves
        .iter()
        .map(|c| curve_shape(c, max_incidence))
        .collect();
    let identification: BTreeMap<String, Identification> = match &library {
        Some(lib) => run_library
            .curves
            .iter()
            .map(|c| (c.name.clone(), lib.identify(c, max_incidence)))
            .collect(),
        None => BTreeMap::new(),
    };
    let mut map = LabelledMap::new(points, meta, "the room map")?;
    map.mesh = Some(mesh);
    map.radar_returns = radar_returns;
    map.validate("the room map")?;
    let outputs = stages.run("write outputs", || {
        let mut outputs = Vec::new();
        for name in ["map.glb", "map.mcap", "map.ply"] {
            let path = staging.path(name);
            let t = Instant::now();
            fusemap_io::write_map(&path, &map, Some(&config_text))?;
            let bytes = std::fs::metadata(&path)
                .map_err(|error| PipelineError::Os {
                    path: path.clone(),
                    error,
                })?
                .len();
            outputs.push(Output {
                file: name.into(),
                bytes,
                write_seconds: t.elapsed().as_secs_f64(),
            });
        }
        crate::outputs::write_text(&staging.path("pipeline.toml"), &config_text)?;
        run_library.write(&staging.path("scattering_library.json"))?;
        Ok(outputs)
    })?;
    let metrics = RoomMetrics {
        dataset: root.display().to_string(),
        point_count: map.points.len(),
        stations: stations.stations.len(),
        registration,
        points: counts,
        colour,
        materials,
        radar,
        mesh: mesh_stats,
        curve_shapes,
        curve_max_incidence_deg: config.radar.curve_max_incidence_deg,
        identification,
        points_per_material: per_material,
        truth,
        stages: stages.times,
        skipped: stages.skipped,
        warnings,
        outputs,
        total_seconds: started.elapsed().as_secs_f64(),
    };
    let report = report::write_report(&staging.path(""), &map, &metrics)?;
    crate::outputs::write_text(&staging.path("report.md"), &report)?;
    crate::outputs::write_json(&staging.path("metrics.json"), &metrics)?;
    staging.commit()?;
    Ok(metrics)
}
