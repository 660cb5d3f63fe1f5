//! The extrinsic job behind `fusemap calibrate lidar-camera`: from the dataset's initial guess
//! of the RGB camera's pose, refine `T_camera_lidar` on the edges of every capture that has
//! both a LiDAR scan and an RGB image (seed 002 section 5.1, after Yuan et al. 2021), and write
//! the extrinsic, the per-radius report, overlays of the projected scan before and after, and
//! the errors against the dataset's truth when it has one.

use crate::classify_job::panchromatic_image;
use crate::outputs::{create_dir, write_json, write_toml};
use crate::truth::{PoseError, truth_extrinsic};
use crate::{PipelineError, Result};
use fusemap_core::camera::CameraModel;
use fusemap_core::image::{Image, PixelData};
use fusemap_core::{Pose, PoseRecord};
use fusemap_io::manifest::{CaptureEntry, DatasetManifest, SensorEntry};
use fusemap_lidar_camera::Pair;
use fusemap_lidar_camera::edge_refine::{EdgeScene, RefineSettings, Stage, refine, visible_edges};
use fusemap_lidar_camera::image_edges::{CannySettings, ImageEdges};
use fusemap_lidar_camera::lidar_edges::{EdgePoint, EdgeSettings, lidar_edges};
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
    pub canny: CannySettings,
    pub refine: RefineSettings,
}

impl Default for LidarCameraJob {
    fn default() -> Self {
        LidarCameraJob {
            camera: "rgb".into(),
            // 1 m voxels: a single Livox-class scan (100,000 points, 2 cm range noise) puts
            // too few points in 0.5 m cubes for both planes of an edge.
            edges: EdgeSettings::outdoor(),
            canny: CannySettings::default(),
            refine: RefineSettings::default(),
        }
    }
}

/// One capture's share of the fit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SceneSummary {
    pub station: usize,
    pub lidar_edge_points: usize,
    pub image_edge_pixels: usize,
}

/// What `calibrate lidar-camera` measured.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LidarCameraMetrics {
    pub scenes: Vec<SceneSummary>,
    pub stages: Vec<Stage>,
    pub initial: PoseRecord,
    pub refined: PoseRecord,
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
    let initial = t_head_camera.inverse() * t_head_lidar;
    let start = std::time::Instant::now();
    let captures = load_captures(root, &m, cam, job, &camera, &initial)?;
    let scenes: Vec<EdgeScene> = captures
        .iter()
        .map(|c| EdgeScene {
            edges: &c.edges,
            image: &c.image_edges,
            camera: &camera,
        })
        .collect();
    let r = refine(&scenes, initial, &job.refine)?;
    let seconds = start.elapsed().as_secs_f64();
    create_dir(out)?;
    for c in &captures {
        for (name, p) in [("before", &initial), ("after", &r.pose)] {
            let img = overlay(&c.image, &c.cloud, &c.edges, p, &camera);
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
    let checks = truth.and_then(|t| check_pairs(&captures, &t, &camera));
    let check = |p: &Pose| {
        checks
            .as_ref()
            .map(|c| reprojection(c, |x| camera.project(&(p * x))))
    };
    let metrics = LidarCameraMetrics {
        scenes: captures
            .iter()
            .map(|c| SceneSummary {
                station: c.station,
                lidar_edge_points: c.edges.len(),
                image_edge_pixels: c.image_edges.pixels().len(),
            })
            .collect(),
        stages: r.stages.clone(),
        initial: PoseRecord::from(&initial),
        refined: PoseRecord::from(&r.pose),
        initial_error: error(&initial),
        refined_error: error(&r.pose),
        check_initial: check(&initial),
        check_refined: check(&r.pose),
        seconds,
    };
    write_json(&out.join("metrics.json"), &metrics)?;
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

/// Every capture with a LiDAR scan and an image of the camera: its edges, the LiDAR's kept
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
        let cloud = fusemap_io::read_cloud(&root.join(scan))?;
        let cloud = cloud.positions().to_vec();
        let points: Vec<Point3<f64>> = cloud
            .iter()
            .map(|p| Point3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2])))
            .collect();
        // A capture without edges is left out; the fit fails only when none has any.
        let found = lidar_edges(&points, &job.edges, scan).and_then(|e| {
            Ok((
                visible_edges(&e, &cloud, initial, camera),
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
            "station {}: {} LiDAR edge points in view, {} image edge pixels",
            c.station,
            edges.len(),
            image_edges.pixels().len()
        );
        captures.push(Capture {
            station: c.station,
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

/// 24 scan points spread over the first capture's view, each with its pixel at the truth.
fn check_pairs(captures: &[Capture], truth: &Pose, camera: &CameraModel) -> Option<Vec<Pair>> {
    let seen: Vec<Pair> = captures
        .first()?
        .cloud
        .iter()
        .filter_map(|p| {
            let point = Point3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2]));
            let pixel = camera.project(&(truth * point))?;
            camera.contains(&pixel).then_some(Pair { point, pixel })
        })
        .collect();
    (seen.len() >= 24).then(|| {
        seen.iter()
            .step_by(seen.len() / 24)
            .take(24)
            .copied()
            .collect()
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
