//! `fusemap import kitti DIR --out DATASET`: KITTI recordings as a fusemap dataset, so the
//! LiDAR-camera calibration (and anything else that reads datasets) runs on them as on our
//! own. Three layouts are read:
//!
//! - the object benchmark's: `velodyne/NNNNNN.bin`, `image_2/NNNNNN.png`, `calib/NNNNNN.txt`;
//! - a raw drive's: `velodyne_points/data/*.bin`, `image_02/data/*.png` (with the drive's
//!   `timestamps.txt`), and `calib_cam_to_cam.txt` with `calib_velo_to_cam.txt` in the drive
//!   folder or the date folder above it;
//! - one folder of frames, each `NAME.bin`, `NAME.png` and `NAME.txt` side by side.
//!
//! The dataset keeps the scans as `.bin` and the images as PNG (copied as they are), has the
//! Velodyne as the head (`T_head_velodyne` = identity), and camera 2 with the model of its
//! rectified projection `P2` (no distortion: the images are rectified) and, as truth,
//! `T_head_camera_2 = T_camera2_velodyne^-1` with `P2`'s fourth column
//! ([`fusemap_io::kitti::KittiCalib::t_camera_lidar`]). The initial guess is the published
//! calibration, or that moved by a seeded random rotation and translation of given sizes (to
//! measure a calibration from a known distance). Frames whose camera models differ each get
//! their own model file (`rgb_intrinsics`); frames whose LiDAR-camera calibrations differ
//! (drives of different days) are refused together, since one dataset has one rig.

use crate::staging::Staging;
use crate::{PipelineError, Result};
use fusemap_core::camera::CameraModel;
use fusemap_core::{Pose, PoseRecord};
use fusemap_io::kitti::KittiCalib;
use fusemap_io::manifest::{CaptureEntry, DatasetManifest, SensorEntry};
use nalgebra::{Translation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// What to import.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct KittiImport {
    /// Frame names to keep (file stems, e.g. `000000`); all when `None`.
    pub frames: Option<Vec<String>>,
    /// Start the camera's initial guess this far from the published calibration.
    pub perturb: Option<Perturbation>,
}

/// A seeded random displacement of the initial guess: a rotation of `deg` degrees about a
/// random axis (about the camera centre) and a translation of `m` metres in a random
/// direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Perturbation {
    pub deg: f64,
    pub m: f64,
    pub seed: u64,
}

/// What was imported.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ImportSummary {
    pub layout: &'static str,
    pub frames: Vec<String>,
    /// Frames left out, with the reason.
    pub skipped: Vec<String>,
    /// Whether the frames' camera models differ (each then has its own).
    pub per_capture_cameras: bool,
}

/// One frame's files and calibration.
struct Frame {
    name: String,
    scan: PathBuf,
    image: PathBuf,
    calib: KittiCalib,
    stamp_ns: u64,
}

/// Imports the KITTI recording at `dir` into a dataset at `out` (written all at once, or
/// not at all).
pub fn import_kitti(dir: &Path, job: &KittiImport, out: &Path) -> Result<ImportSummary> {
    let (layout, mut frames, mut skipped) = find_frames(dir)?;
    if let Some(keep) = &job.frames {
        if let Some(missing) = keep.iter().find(|k| !frames.iter().any(|f| &f.name == *k)) {
            return Err(invalid(dir, format!("has no frame {missing}")));
        }
        frames.retain(|f| keep.contains(&f.name));
    }
    let first = frames
        .first()
        .ok_or_else(|| invalid(dir, format!("holds no complete frame ({layout} layout)")))?;
    let truth = first.calib.t_camera_lidar()?;
    for f in &frames[1..] {
        let other = f.calib.t_camera_lidar()?;
        if other.rotation.angle_to(&truth.rotation) > 1e-9
            || (other.translation.vector - truth.translation.vector).norm() > 1e-9
        {
            return Err(invalid(
                dir,
                format!(
                    "frames {} and {} have different LiDAR-camera calibrations (drives of \
                     different days): import them into separate datasets (--frames)",
                    first.name, f.name
                ),
            ));
        }
    }
    let staging = Staging::new(out, "import kitti")?;
    for sub in ["lidar", "rgb", "truth"] {
        crate::outputs::create_dir(&staging.path(sub))?;
    }
    let mut cameras = Vec::new();
    let mut captures = Vec::new();
    for (station, f) in frames.iter().enumerate() {
        // Both files are checked by reading them, then copied as they are.
        let scan = fusemap_io::kitti::read_velodyne(&f.scan)?;
        if scan.is_empty() {
            skipped.push(format!("{}: the scan has no points", f.name));
            continue;
        }
        let image = fusemap_io::png::read_png(&f.image)?;
        let k = f.calib.camera_matrix();
        cameras.push(CameraModel {
            width: image.width() as u32,
            height: image.height() as u32,
            fx: k[(0, 0)],
            fy: k[(1, 1)],
            cx: k[(0, 2)],
            cy: k[(1, 2)],
            distortion: [0.0; 5],
        });
        let (lidar, rgb) = (
            format!("lidar/{}.bin", f.name),
            format!("rgb/{}.png", f.name),
        );
        copy(&f.scan, &staging.path(&lidar))?;
        copy(&f.image, &staging.path(&rgb))?;
        captures.push(CaptureEntry {
            station,
            stamp_ns: f.stamp_ns,
            turntable_deg: 0.0,
            illuminant_k: None,
            files: BTreeMap::from([("lidar".into(), lidar), ("rgb".into(), rgb)]),
        });
    }
    let Some(camera) = cameras.first().copied() else {
        return Err(invalid(dir, "no frame has a scan with points"));
    };
    let per_capture_cameras = cameras.iter().any(|c| *c != camera);
    fusemap_io::camera_yaml::write_camera_yaml(
        &staging.path("rgb/intrinsics.yaml"),
        "rgb",
        &camera,
    )?;
    if per_capture_cameras {
        for (c, model) in captures.iter_mut().zip(&cameras) {
            let name = format!("rgb/{}.yaml", frame_of(c));
            fusemap_io::camera_yaml::write_camera_yaml(&staging.path(&name), "rgb", model)?;
            c.files.insert("rgb_intrinsics".into(), name);
        }
    }
    let t_head_camera = truth.inverse();
    let mut truths = BTreeMap::new();
    truths.insert("T_head_velodyne", PoseRecord::from(&Pose::identity()));
    truths.insert("T_head_camera_2", PoseRecord::from(&t_head_camera));
    crate::outputs::write_toml(&staging.path("truth/extrinsics.toml"), &truths)?;
    let guess = job
        .perturb
        .map_or(t_head_camera, |p| perturbed(&truth, p).inverse());
    let manifest = DatasetManifest {
        name: dir
            .file_name()
            .map_or("kitti".into(), |n| n.to_string_lossy().into_owned()),
        seed: None,
        scene: None,
        generator: format!("fusemap import kitti ({layout} layout)"),
        sensors: vec![
            SensorEntry {
                name: "lidar".into(),
                kind: "lidar".into(),
                frame: "velodyne".into(),
                parent: "head".into(),
                intrinsics: None,
                extrinsic: Some(PoseRecord::from(&Pose::identity())),
                initial_guess: None,
                bands_nm: None,
                fwhm_nm: None,
                mosaic: None,
            },
            SensorEntry {
                name: "rgb".into(),
                kind: "camera".into(),
                frame: "camera_2".into(),
                parent: "head".into(),
                intrinsics: Some("rgb/intrinsics.yaml".into()),
                extrinsic: None,
                initial_guess: Some(PoseRecord::from(&guess)),
                bands_nm: None,
                fwhm_nm: None,
                mosaic: None,
            },
        ],
        captures,
        files: BTreeMap::new(),
        truth: BTreeMap::from([("extrinsics".into(), "truth/extrinsics.toml".into())]),
    };
    fusemap_io::manifest::write_manifest(&staging.path("dataset.toml"), &manifest)?;
    let names = manifest.captures.iter().map(frame_of).collect();
    staging.commit()?;
    Ok(ImportSummary {
        layout,
        frames: names,
        skipped,
        per_capture_cameras,
    })
}

/// The frame name of a capture (its scan's file stem).
fn frame_of(c: &CaptureEntry) -> String {
    c.files
        .get("lidar")
        .and_then(|f| Path::new(f).file_stem())
        .map_or_else(String::new, |s| s.to_string_lossy().into_owned())
}

/// `truth` (`T_camera_lidar`) turned by `p.deg` about a random axis through the camera centre
/// and moved by `p.m` in a random direction.
pub fn perturbed(truth: &Pose, p: Perturbation) -> Pose {
    let mut rng = rand::rngs::StdRng::seed_from_u64(p.seed);
    let mut unit = || loop {
        let v = Vector3::new(
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
            rng.gen_range(-1.0..1.0),
        );
        if let Some(u) = v.try_normalize(0.1) {
            return u;
        }
    };
    let (axis, shift) = (unit(), unit());
    Pose::from_parts(
        Translation3::from(truth.translation.vector + shift * p.m),
        UnitQuaternion::from_scaled_axis(axis * p.deg.to_radians()) * truth.rotation,
    )
}

fn invalid(dir: &Path, what: impl std::fmt::Display) -> PipelineError {
    PipelineError::Invalid(format!("{}: {what}", dir.display()))
}

fn copy(from: &Path, to: &Path) -> Result<()> {
    std::fs::copy(from, to).map_err(|error| PipelineError::Os {
        path: to.into(),
        error,
    })?;
    Ok(())
}

/// The `.bin` files of `dir`, by name.
fn scans_in(dir: &Path) -> Result<Vec<(String, PathBuf)>> {
    let entries = std::fs::read_dir(dir).map_err(|error| PipelineError::Os {
        path: dir.into(),
        error,
    })?;
    let mut scans: Vec<(String, PathBuf)> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x.eq_ignore_ascii_case("bin")))
        .filter_map(|p| Some((p.file_stem()?.to_string_lossy().into_owned(), p)))
        .collect();
    scans.sort();
    Ok(scans)
}

/// Where a frame's calibration comes from.
enum CalibSource {
    /// Its own object-benchmark calibration file.
    File(PathBuf),
    /// The drive's, shared by every frame.
    Shared(Box<KittiCalib>),
}

/// The layout of `dir`, its complete frames (in name order), and the frames left out with
/// the reason.
fn find_frames(dir: &Path) -> Result<(&'static str, Vec<Frame>, Vec<String>)> {
    let (layout, listed, stamps): (
        &'static str,
        Vec<(String, PathBuf, PathBuf, CalibSource)>,
        _,
    ) = if dir.join("velodyne").is_dir() {
        let listed = scans_in(&dir.join("velodyne"))?
            .into_iter()
            .map(|(name, scan)| {
                let image = dir.join("image_2").join(format!("{name}.png"));
                let calib = dir.join("calib").join(format!("{name}.txt"));
                (name, scan, image, CalibSource::File(calib))
            })
            .collect();
        ("object", listed, Vec::new())
    } else if dir.join("velodyne_points").is_dir() {
        let calib_file = |name: &str| {
            [dir.join(name), dir.join("..").join(name)]
                .into_iter()
                .find(|p| p.is_file())
                .ok_or_else(|| {
                    invalid(
                        dir,
                        format!("a raw drive needs {name} in it or the folder above"),
                    )
                })
        };
        let calib = fusemap_io::kitti::read_raw_calib(
            &calib_file("calib_cam_to_cam.txt")?,
            &calib_file("calib_velo_to_cam.txt")?,
        )?;
        let listed = scans_in(&dir.join("velodyne_points").join("data"))?
            .into_iter()
            .map(|(name, scan)| {
                let image = dir
                    .join("image_02")
                    .join("data")
                    .join(format!("{name}.png"));
                (name, scan, image, CalibSource::Shared(Box::new(calib)))
            })
            .collect();
        let stamps = raw_stamps(&dir.join("image_02").join("timestamps.txt"))?;
        ("raw", listed, stamps)
    } else {
        let listed = scans_in(dir)?
            .into_iter()
            .map(|(name, scan)| {
                let image = dir.join(format!("{name}.png"));
                let calib = dir.join(format!("{name}.txt"));
                (name, scan, image, CalibSource::File(calib))
            })
            .collect();
        ("flat", listed, Vec::new())
    };
    let (mut frames, mut skipped) = (Vec::new(), Vec::new());
    for (k, (name, scan, image, source)) in listed.into_iter().enumerate() {
        if !image.is_file() {
            skipped.push(format!("{name}: no image {}", image.display()));
            continue;
        }
        let calib = match source {
            CalibSource::Shared(c) => *c,
            CalibSource::File(path) if path.is_file() => fusemap_io::kitti::read_calib(&path)?,
            CalibSource::File(path) => {
                skipped.push(format!("{name}: no calibration {}", path.display()));
                continue;
            }
        };
        // A raw drive's frame n is line n of its time stamps; other frames are 0.1 s apart
        // (the benchmark's frames carry no time).
        let number = name.parse::<usize>().unwrap_or(k);
        let stamp_ns = stamps
            .get(number)
            .copied()
            .unwrap_or(k as u64 * 100_000_000);
        frames.push(Frame {
            name,
            scan,
            image,
            calib,
            stamp_ns,
        });
    }
    Ok((layout, frames, skipped))
}

/// A raw drive's time stamps (`YYYY-MM-DD HH:MM:SS.fffffffff` a line) as nanoseconds since
/// 1970 (UTC, as the drives were logged); none when the file is absent.
fn raw_stamps(path: &Path) -> Result<Vec<u64>> {
    let Ok(text) = std::fs::read_to_string(path) else {
        return Ok(Vec::new());
    };
    text.lines()
        .filter(|l| !l.trim().is_empty())
        .enumerate()
        .map(|(n, line)| {
            parse_stamp(line.trim()).ok_or_else(|| {
                PipelineError::Invalid(format!(
                    "{}: line {}: '{line}' is not a time stamp (YYYY-MM-DD HH:MM:SS.fff)",
                    path.display(),
                    n + 1
                ))
            })
        })
        .collect()
}

/// `YYYY-MM-DD HH:MM:SS[.fraction]` as nanoseconds since 1970-01-01 (days by Howard
/// Hinnant's `days_from_civil`).
pub fn parse_stamp(s: &str) -> Option<u64> {
    let (date, time) = s.split_once(' ')?;
    let d: Vec<i64> = date
        .split('-')
        .map(|v| v.parse().ok())
        .collect::<Option<_>>()?;
    let (hms, fraction) = time.split_once('.').unwrap_or((time, ""));
    let t: Vec<u64> = hms
        .split(':')
        .map(|v| v.parse().ok())
        .collect::<Option<_>>()?;
    let ([y, m, day], [hh, mm, ss]) = (d.as_slice(), t.as_slice()) else {
        return None;
    };
    if !(1..=12).contains(m) || !(1..=31).contains(day) || *hh > 23 || *mm > 59 || *ss > 60 {
        return None;
    }
    let y = if *m <= 2 { y - 1 } else { *y };
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let doy = (153 * (m + if *m > 2 { -3 } else { 9 }) + 2) / 5 + day - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    let days = u64::try_from(era * 146_097 + doe - 719_468).ok()?;
    let digits: String = fraction.chars().take(9).collect();
    if !digits.chars().all(|c| c.is_ascii_digit()) {
        return None;
    }
    let ns = if digits.is_empty() {
        0
    } else {
        digits.parse::<u64>().ok()? * 10u64.pow(9 - digits.len() as u32)
    };
    Some(((days * 24 + hh) * 60 + mm) * 60_000_000_000 + ss * 1_000_000_000 + ns)
}
