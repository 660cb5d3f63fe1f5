//! The extrinsic job behind `fusemap calibrate lidar-camera`: from the dataset's initial guess
//! of the RGB camera's pose, or from the DLT of LiDAR-pixel pairs when they are given (seed
//! 002's chain: DLT, then edges), refine `T_camera_lidar` on the edges of every capture that has
//! both a LiDAR scan and an RGB image (seed 002 section 5.1, after Yuan et al. 2021), and write
//! the extrinsic, the per-radius report, how far the result can be trusted (standard
//! deviations, unfixed axes, whether it moved away from the edges), overlays of the projected
//! scan before and after, and the errors against the dataset's truth when it has one.
//!
//! A capture may carry its own camera model (a `<camera>_intrinsics` file, as KITTI frames
//! of different drives do); a scan in a spinning LiDAR's laser order (or with a `ring`
//! column) gives silhouettes as well as creases.

use crate::classify_job::panchromatic_image;
use crate::outputs::{write_json, write_toml};
use crate::truth::{PoseError, truth_extrinsic};
use crate::{PipelineError, Result};
use fusemap_core::camera::CameraModel;
use fusemap_core::image::{Image, PixelData};
use fusemap_core::{Pose, PoseRecord};
use fusemap_io::manifest::{CaptureEntry, DatasetManifest, SensorEntry};
use fusemap_lidar_camera::Pair;
use fusemap_lidar_camera::depth_edges::{DepthEdgeSettings, depth_edges, scan_rings};
use fusemap_lidar_camera::dlt_start::dlt_start;
use fusemap_lidar_camera::edge_refine::{EdgeScene, RefineSettings, Stage, refine, visible_edges};
use fusemap_lidar_camera::image_edges::{CannySettings, ImageEdges};
use fusemap_lidar_camera::lidar_edges::{EdgeKind, EdgePoint, EdgeSettings, lidar_edges};
use fusemap_lidar_camera::refine_quality::Uncertainty;
use fusemap_lidar_camera::report::{Reprojection, reprojection};
use nalgebra::Point3;
use serde::Serialize;
use std::path::Path;

/// What the job is asked to do.
#[derive(Debug, Clone, PartialEq)]
pub struct LidarCameraJob {
    /// The camera sensor's name in the manifest.
    pub camera: String,
    pub edges: EdgeSettings,
    /// Silhouettes of scans in laser order (`None`: creases only).
    pub silhouettes: Option<DepthEdgeSettings>,
    pub canny: CannySettings,
    pub refine: RefineSettings,
    /// LiDAR-pixel pairs (CSV `id,x_m,y_m,z_m,u_px,v_px`: a LiDAR-frame point and the pixel
    /// it is seen at) whose DLT starts the refinement instead of the dataset's guess.
    pub pairs: Option<std::path::PathBuf>,
}

/// The DLT start as the metrics give it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DltSummary {
    pub pairs: usize,
    /// The DLT's focal lengths against the camera model's, pixels.
    pub focal_px: [f64; 2],
    pub camera_focal_px: [f64; 2],
    /// The pairs reprojected through the camera model at the DLT's pose, RMS pixels.
    pub rms_px: f64,
}

/// The DLT's focal lengths may differ from the calibrated ones by this fraction before the
/// pairs are called into question.
const FOCAL_TOLERANCE: f64 = 0.1;

/// Pairs picked by hand land within a few pixels of their points; a DLT start whose pairs
/// reproject further than this (RMS pixels) through the camera is built on mismatched pairs.
const MAX_PAIR_RMS_PX: f64 = 10.0;

impl Default for LidarCameraJob {
    fn default() -> Self {
        LidarCameraJob {
            camera: "rgb".into(),
            // 1 m voxels: a single Livox-class scan (100,000 points, 2 cm range noise) puts
            // too few points in 0.5 m cubes for both planes of an edge.
            edges: EdgeSettings::outdoor(),
            silhouettes: Some(DepthEdgeSettings::default()),
            canny: CannySettings::default(),
            refine: RefineSettings::default(),
            pairs: None,
        }
    }
}

/// One capture's share of the fit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SceneSummary {
    pub station: usize,
    /// Edge points in view at the start, creases and silhouettes together.
    pub lidar_edge_points: usize,
    pub silhouette_points: usize,
    pub image_edge_pixels: usize,
    /// The Canny thresholds the image's edges were found with, low and high.
    pub canny: [f32; 2],
}

/// What `calibrate lidar-camera` measured.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LidarCameraMetrics {
    pub scenes: Vec<SceneSummary>,
    pub stages: Vec<Stage>,
    /// The DLT the refinement started from, when pairs were given.
    pub dlt_start: Option<DltSummary>,
    pub initial: PoseRecord,
    pub refined: PoseRecord,
    /// Standard deviations of the result from the fit's Hessian (lower bounds: neighbouring
    /// edge points are not independent).
    pub uncertainty: Option<Uncertainty>,
    /// How far silhouettes lie beyond their near returns, degrees of azimuth.
    pub outline_offset_deg: f64,
    /// Median distance of the projected edge points from image edges running their way,
    /// pixels, at the start and at the result.
    pub edge_distance_px: [f64; 2],
    /// Why the result should not be trusted as it stands (empty when nothing says so): axes
    /// the edges do not fix, a result further from the edges (or, with a truth, its check
    /// points further from their pixels) than the start.
    pub warnings: Vec<String>,
    /// Against the truth's `T_camera_lidar`, when the dataset has one.
    pub initial_error: Option<PoseError>,
    pub refined_error: Option<PoseError>,
    /// U and V errors of 24 scan points against their true pixels (truth only), initial and
    /// refined, as seed 002's Tables 1-2.
    pub check_initial: Option<Reprojection>,
    pub check_refined: Option<Reprojection>,
    pub seconds: f64,
}

/// One capture's inputs.
struct Capture {
    station: usize,
    camera: CameraModel,
    cloud: Vec<[f32; 3]>,
    image: Image,
    edges: Vec<EdgePoint>,
    image_edges: ImageEdges,
}

/// Runs the job on the dataset at `root`, writing into `out`.
pub fn calibrate_lidar_camera(
    root: &Path,
    job: &LidarCameraJob,
    out: &Path,
) -> Result<LidarCameraMetrics> {
    let m = fusemap_io::manifest::read_manifest(&root.join("dataset.toml"))?;
    let invalid = |what: String| PipelineError::Invalid(format!("{}: {what}", root.display()));
    let cam = m
        .sensors
        .iter()
        .find(|s| s.name == job.camera)
        .ok_or_else(|| invalid(format!("no sensor named {}", job.camera)))?;
    let lidar = m
        .sensors
        .iter()
        .find(|s| s.kind == "lidar")
        .ok_or_else(|| invalid("no lidar sensor".into()))?;
    let intrinsics = cam
        .intrinsics
        .as_ref()
        .ok_or_else(|| invalid(format!("{} has no intrinsics file", cam.name)))?;
    let camera = fusemap_io::camera_yaml::read_camera_yaml(&root.join(intrinsics))?;
    let pose = |r: Option<PoseRecord>, what: &str| {
        r.and_then(|r| r.to_pose())
            .ok_or_else(|| invalid(format!("{what} is missing or not a pose")))
    };
    let t_head_lidar = pose(
        lidar.extrinsic.or(lidar.initial_guess),
        "the lidar extrinsic",
    )?;
    let t_head_camera = pose(
        cam.initial_guess.or(cam.extrinsic),
        "the camera's initial guess",
    )?;
    let mut warnings = Vec::new();
    let (initial, dlt_summary) = match &job.pairs {
        None => (t_head_camera.inverse() * t_head_lidar, None),
        Some(path) => {
            let (_, rows) = fusemap_io::points_csv::read_id_table(
                path,
                &[&["id", "x_m", "y_m", "z_m", "u_px", "v_px"]],
            )?;
            let pairs: Vec<Pair> = rows
                .iter()
                .map(|(_, v)| Pair {
                    point: Point3::new(v[0], v[1], v[2]),
                    pixel: nalgebra::Point2::new(v[3], v[4]),
                })
                .collect();
            let d = dlt_start(&camera, &pairs)
                .map_err(|e| PipelineError::Invalid(format!("{}: {e}", path.display())))?;
            if d.reprojection.rms.is_nan() || d.reprojection.rms > MAX_PAIR_RMS_PX {
                return Err(PipelineError::Invalid(format!(
                    "{}: the DLT's pose reprojects the {} pairs {:.1} px RMS through the \
                     camera (at most {MAX_PAIR_RMS_PX} px for a usable start): are the points \
                     and pixels matched?",
                    path.display(),
                    d.pairs,
                    d.reprojection.rms
                )));
            }
            if d.focal_disagreement() > FOCAL_TOLERANCE {
                warnings.push(format!(
                    "the DLT of {} puts the focal length at {:.0} x {:.0} px against the \
                     camera's {:.0} x {:.0}: the pairs may be mismatched, and the start with them",
                    path.display(),
                    d.focal_px[0],
                    d.focal_px[1],
                    d.camera_focal_px[0],
                    d.camera_focal_px[1]
                ));
            }
            let summary = DltSummary {
                pairs: d.pairs,
                focal_px: d.focal_px,
                camera_focal_px: d.camera_focal_px,
                rms_px: d.reprojection.rms,
            };
            (d.pose, Some(summary))
        }
    };
    let start = std::time::Instant::now();
    let captures = load_captures(root, &m, cam, job, &camera, &initial)?;
    let scenes: Vec<EdgeScene> = captures
        .iter()
        .map(|c| EdgeScene {
            edges: &c.edges,
            image: &c.image_edges,
            camera: &c.camera,
        })
        .collect();
    let r = refine(&scenes, initial, &job.refine)?;
    let seconds = start.elapsed().as_secs_f64();
    let staging = crate::staging::Staging::new(out, "calibrate lidar-camera")?;
    let out = &staging.dir().to_path_buf();
    for c in &captures {
        for (name, p) in [("before", &initial), ("after", &r.pose)] {
            let img = overlay(&c.image, &c.cloud, &c.edges, p, &c.camera);
            let path = out.join(format!("overlay_{name}_{:03}.png", c.station));
            fusemap_io::png::write_png(&path, &img)?;
        }
    }
    write_extrinsic(&out.join("extrinsic.toml"), &r.pose, &t_head_lidar)?;
    // The true `T_camera_lidar` from the true mounts of both sensors on the head.
    let truth_mount = |frame: &str| truth_extrinsic(root, &m, &format!("T_head_{frame}"));
    let truth = truth_mount(&cam.frame)
        .zip(truth_mount(&lidar.frame))
        .map(|(camera, lidar)| camera.inverse() * lidar);
    let error = |p: &Pose| truth.map(|t| PoseError::between(p, &t));
    let checks = truth.and_then(|t| check_pairs(&captures, &t));
    let check = |p: &Pose| {
        checks
            .as_ref()
            .map(|(c, cam)| reprojection(c, |x| cam.project(&(p * x))))
    };
    let (check_initial, check_refined) = (check(&initial), check(&r.pose));
    warnings.extend(
        r.unobservable
            .iter()
            .map(|axis| format!("the edges do not fix the {axis} better than the start was known")),
    );
    if r.moved_away {
        warnings.push(format!(
            "the result puts the LiDAR edges further from the image's edges than the start did \
             (median {:.2} px against {:.2} px): it moved away from what it fitted",
            r.edge_distance_px[1], r.edge_distance_px[0]
        ));
    }
    if let (Some(a), Some(b)) = (&check_initial, &check_refined)
        && b.rms > a.rms
    {
        warnings.push(format!(
            "the check points reproject further from their true pixels after the fit than \
             before ({:.2} px RMS against {:.2} px)",
            b.rms, a.rms
        ));
    }
    for w in &warnings {
        tracing::warn!("{w}");
    }
    let metrics = LidarCameraMetrics {
        scenes: captures
            .iter()
            .map(|c| SceneSummary {
                station: c.station,
                lidar_edge_points: c.edges.len(),
                silhouette_points: c
                    .edges
                    .iter()
                    .filter(|e| e.kind != EdgeKind::Crease)
                    .count(),
                image_edge_pixels: c.image_edges.pixels().len(),
                canny: c.image_edges.thresholds(),
            })
            .collect(),
        stages: r.stages.clone(),
        dlt_start: dlt_summary,
        initial: PoseRecord::from(&initial),
        refined: PoseRecord::from(&r.pose),
        uncertainty: r.uncertainty,
        outline_offset_deg: r.outline_offset_deg,
        edge_distance_px: r.edge_distance_px,
        warnings,
        initial_error: error(&initial),
        refined_error: error(&r.pose),
        check_initial,
        check_refined,
        seconds,
    };
    write_json(&out.join("metrics.json"), &metrics)?;
    staging.commit()?;
    Ok(metrics)
}

/// The image capture `c` holds of camera `cam`, with its file's name, or `None` when it has
/// none: an RGB (or grey) camera's own PNG, or a multispectral camera's pseudo-panchromatic
/// image, whose edges are those of every band at the sensor's full resolution.
fn camera_image(
    root: &Path,
    m: &DatasetManifest,
    cam: &SensorEntry,
    c: &CaptureEntry,
) -> Result<Option<(Image, String)>> {
    let multispectral = cam.kind == "multispectral";
    let role = if multispectral {
        "multispectral_raw"
    } else {
        cam.name.as_str()
    };
    let Some(rel) = c.files.get(role) else {
        return Ok(None);
    };
    let image = if multispectral {
        panchromatic_image(root, m, c)?
    } else {
        fusemap_io::png::read_png(&root.join(rel))?
    };
    Ok(Some((image, rel.clone())))
}

/// Every capture with a LiDAR scan and an image of the camera: its camera model (its own
/// `<camera>_intrinsics` file, else the sensor's `camera`) and its edges, the LiDAR's kept
/// where the camera sees them at `initial`.
fn load_captures(
    root: &Path,
    m: &DatasetManifest,
    cam: &SensorEntry,
    job: &LidarCameraJob,
    camera: &CameraModel,
    initial: &Pose,
) -> Result<Vec<Capture>> {
    let (mut captures, mut skipped) = (Vec::new(), Vec::new());
    for c in &m.captures {
        let Some(scan) = c.files.get("lidar") else {
            continue;
        };
        let Some((image, img)) = camera_image(root, m, cam, c)? else {
            continue;
        };
        let camera = match c.files.get(&format!("{}_intrinsics", cam.name)) {
            Some(own) => fusemap_io::camera_yaml::read_camera_yaml(&root.join(own))?,
            None => *camera,
        };
        if (camera.width as usize, camera.height as usize) != (image.width(), image.height()) {
            return Err(PipelineError::Invalid(format!(
                "{}: {img} is {} x {} pixels, its camera model {} x {}",
                root.display(),
                image.width(),
                image.height(),
                camera.width,
                camera.height
            )));
        }
        let scan_cloud = fusemap_io::read_cloud(&root.join(scan))?;
        let cloud = scan_cloud.positions().to_vec();
        let points: Vec<Point3<f64>> = cloud
            .iter()
            .map(|p| Point3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2])))
            .collect();
        // A capture without edges is left out; the fit fails only when none has any.
        let found = scan_edges(&points, scan_cloud.column("ring"), job, scan).and_then(|e| {
            Ok((
                visible_edges(&e, &cloud, initial, &camera),
                ImageEdges::detect(&image, job.canny, &img)?,
            ))
        });
        let (edges, image_edges) = match found {
            Ok(found) => found,
            Err(e) => {
                tracing::warn!("station {} left out: {e}", c.station);
                skipped.push(e.to_string());
                continue;
            }
        };
        tracing::info!(
            "station {}: {} LiDAR edge points in view, {} image edge pixels (Canny {:?})",
            c.station,
            edges.len(),
            image_edges.pixels().len(),
            image_edges.thresholds()
        );
        captures.push(Capture {
            station: c.station,
            camera,
            cloud,
            image,
            edges,
            image_edges,
        });
    }
    if captures.is_empty() {
        return Err(PipelineError::Invalid(format!(
            "{}: no capture has both a lidar scan and a {} image with edges{}",
            root.display(),
            job.camera,
            skipped.iter().map(|e| format!("; {e}")).collect::<String>()
        )));
    }
    Ok(captures)
}

/// The creases of a scan and, when it is a spinning LiDAR's (in laser order, or with a `ring`
/// column) and the job asks for them, its silhouettes.
fn scan_edges(
    points: &[Point3<f64>],
    ring: Option<&fusemap_core::AttributeColumn>,
    job: &LidarCameraJob,
    scan: &str,
) -> fusemap_core::Result<Vec<EdgePoint>> {
    let creases = lidar_edges(points, &job.edges, scan);
    let Some(settings) = &job.silhouettes else {
        return creases;
    };
    let silhouettes = match scan_rings(points, ring, scan) {
        Ok(rings) => depth_edges(points, &rings, settings),
        Err(e) => {
            tracing::debug!("{scan}: no silhouettes ({e})");
            Vec::new()
        }
    };
    match creases {
        Ok(mut e) => {
            e.extend(silhouettes);
            Ok(e)
        }
        Err(_) if !silhouettes.is_empty() => Ok(silhouettes),
        Err(e) => Err(e),
    }
}

/// 24 scan points spread over the first capture's view, each with its pixel at the truth, and
/// that capture's camera.
fn check_pairs(captures: &[Capture], truth: &Pose) -> Option<(Vec<Pair>, CameraModel)> {
    let first = captures.first()?;
    let camera = first.camera;
    let seen: Vec<Pair> = first
        .cloud
        .iter()
        .filter_map(|p| {
            let point = Point3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2]));
            let pixel = camera.project(&(truth * point))?;
            camera.contains(&pixel).then_some(Pair { point, pixel })
        })
        .collect();
    (seen.len() >= 24).then(|| {
        let pairs = seen
            .iter()
            .step_by(seen.len() / 24)
            .take(24)
            .copied()
            .collect();
        (pairs, camera)
    })
}

/// Writes `T_camera_lidar` and the camera's `T_head_camera` that follows from it.
fn write_extrinsic(path: &Path, t_camera_lidar: &Pose, t_head_lidar: &Pose) -> Result<()> {
    #[derive(Serialize)]
    #[allow(non_snake_case)]
    struct Extrinsic {
        T_camera_lidar: PoseRecord,
        T_head_camera: PoseRecord,
    }
    write_toml(
        path,
        &Extrinsic {
            T_camera_lidar: PoseRecord::from(t_camera_lidar),
            T_head_camera: PoseRecord::from(&(t_head_lidar * t_camera_lidar.inverse())),
        },
    )
}

/// The image, darkened, with the scan projected at `pose`: every fourth point a dot coloured
/// by depth (red at 1 m through green to blue at 5 m and beyond), and the LiDAR edge points
/// as magenta 3 x 3 squares, which lie on the image's edges when the extrinsic is right.
fn overlay(
    image: &Image,
    cloud: &[[f32; 3]],
    edges: &[EdgePoint],
    pose: &Pose,
    camera: &CameraModel,
) -> Image {
    let (w, h) = (image.width(), image.height());
    // Half brightness, whatever the sample type.
    let half = match image.data() {
        PixelData::U8(_) => 0.5,
        PixelData::U16(_) => 0.5 / 257.0,
        PixelData::F32(_) => 127.5,
    };
    let grey = image.channels() < 3;
    let mut rgb: Vec<u8> = (0..w * h)
        .flat_map(|i| {
            let g = |k: usize| {
                let k = if grey { 0 } else { k };
                (image.get(i % w, i / w, k).unwrap_or(0.0) * half) as u8
            };
            [g(0), g(1), g(2)]
        })
        .collect();
    let mut paint = |q: &Point3<f64>, reach: usize, colour: [u8; 3]| {
        let Some(px) = camera.project(q).filter(|px| camera.contains(px)) else {
            return;
        };
        let (x, y) = (px.x as usize, px.y as usize);
        for yy in y.saturating_sub(reach)..(y + reach + 1).min(h) {
            for xx in x.saturating_sub(reach)..(x + reach + 1).min(w) {
                rgb[(yy * w + xx) * 3..(yy * w + xx) * 3 + 3].copy_from_slice(&colour);
            }
        }
    };
    for p in cloud.iter().step_by(4) {
        let q = pose * Point3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2]));
        let t = ((q.z - 1.0) / 4.0).clamp(0.0, 1.0);
        let colour = if t < 0.5 {
            [(255.0 * (1.0 - 2.0 * t)) as u8, (510.0 * t) as u8, 0]
        } else {
            [
                0,
                (255.0 * (2.0 - 2.0 * t)) as u8,
                (510.0 * t - 255.0) as u8,
            ]
        };
        paint(&q, 0, colour);
    }
    for e in edges {
        paint(&(pose * e.point), 1, [255, 0, 255]);
    }
    Image::new(w, h, 3, PixelData::U8(rgb)).unwrap_or_else(|_| image.clone())
}
