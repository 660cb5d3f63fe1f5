//! The extrinsic job behind `fusemap calibrate radar-lidar` (seed 002 section 6): find the
//! corner reflectors in the LiDAR scan, calibrate the radar's channels (on the dataset's
//! calibration capture, or a saved calibration), image the radar scan around where the initial
//! guess puts the reflectors, take the image's strongest peaks, pair them with the LiDAR's
//! reflectors, refine each paired peak on a fine local image, and fit `T_lidar_radar` (Kabsch)
//! with a leave-one-out residual per reflector. Writes `extrinsic.toml`, `reflectors.csv`,
//! the coarse image's projections and `metrics.json` (with the errors against the truth when
//! the dataset has it).

use crate::outputs::{write_json, write_toml};
use crate::radar_job::{load_capture, write_mips};
use crate::truth::{PoseError, truth_extrinsic};
use crate::{PipelineError, Result};
use fusemap_core::csv_fields::csv_fields;
use fusemap_core::plugin::{RadarImager, RadarImagerRole, VoxelGrid};
use fusemap_core::radar::SarCapture;
use fusemap_core::{AttributeColumn, Pose, PoseRecord, Registry};
use fusemap_io::manifest::DatasetManifest;
use fusemap_radar_imager::calibration::ChannelCalibration;
use fusemap_radar_lidar::association::{AssociationSettings, associate};
use fusemap_radar_lidar::lidar_reflectors::{LidarReflector, ReflectorSettings, lidar_reflectors};
use fusemap_radar_lidar::radar_peaks::{PeakSettings, RadarPeak, radar_peaks};
use fusemap_radar_lidar::weighted_fit::{LineOfSightSigma, fit_weighted};
use nalgebra::{Point3, Vector3};
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// What the job is asked to do.
#[derive(Debug, Clone, PartialEq)]
pub struct RadarLidarJob {
    /// A saved channel calibration (`fusemap radar calibrate`); without one the dataset's
    /// calibration capture is used, and without that the radar is imaged uncalibrated.
    pub calibration: Option<PathBuf>,
    /// The radar imager, from the registry.
    pub imager: String,
    /// The coarse image's voxel, metres.
    pub voxel_m: f64,
    /// Margin of the imaged box around where the guess puts the reflectors, metres (the
    /// guess's error at their range, and the point response's half width).
    pub margin_m: f64,
    pub reflectors: ReflectorSettings,
    pub peaks: PeakSettings,
    pub association: AssociationSettings,
    /// A refined radar peak's standard errors along the radar's line of sight and across it
    /// (the range lobe is about four times wider than the cross-range lobes).
    pub radar_sigma: LineOfSightSigma,
}

impl Default for RadarLidarJob {
    fn default() -> Self {
        RadarLidarJob {
            calibration: None,
            imager: "backprojection".into(),
            voxel_m: 0.02,
            margin_m: 0.2,
            reflectors: ReflectorSettings::default(),
            peaks: PeakSettings::default(),
            association: AssociationSettings::default(),
            radar_sigma: LineOfSightSigma {
                along_m: 0.001,
                across_m: 0.0003,
            },
        }
    }
}

/// One paired reflector.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PairedReflector {
    pub lidar: Point3<f64>,
    pub lidar_points: usize,
    /// The refined radar peak, radar frame.
    pub radar: Point3<f64>,
    pub radar_level_db: f64,
    /// `|T radar - lidar|` under the fit of all pairs, metres.
    pub residual_m: f64,
    /// The same under the fit of the other pairs (`None` with fewer than 4 pairs).
    pub leave_one_out_m: Option<f64>,
    /// Distances to the true apex, when the dataset has the truth, metres.
    pub lidar_error_m: Option<f64>,
    pub radar_error_m: Option<f64>,
}

/// What `calibrate radar-lidar` measured.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RadarLidarMetrics {
    pub lidar_reflectors: usize,
    pub radar_peaks: usize,
    pub calibration: String,
    pub grid_origin: [f64; 3],
    pub grid_dims: [usize; 3],
    pub voxel_m: f64,
    pub pairs: Vec<PairedReflector>,
    pub rms_m: f64,
    /// RMS of the residuals in units of their standard errors (about 1 when those are right).
    pub whitened_rms: f64,
    pub initial: Option<PoseRecord>,
    pub t_lidar_radar: PoseRecord,
    pub initial_error: Option<PoseError>,
    pub error: Option<PoseError>,
    pub image_seconds: f64,
    pub seconds: f64,
}

/// Runs the job on the dataset at `root`, writing into `out`.
pub fn calibrate_radar_lidar(
    root: &Path,
    job: &RadarLidarJob,
    out: &Path,
) -> Result<RadarLidarMetrics> {
    let start = Instant::now();
    let m = fusemap_io::manifest::read_manifest(&root.join("dataset.toml"))?;
    let invalid = |what: String| PipelineError::Invalid(format!("{}: {what}", root.display()));
    let (scan_file, scan_station) = m
        .captures
        .iter()
        .find_map(|c| c.files.get("lidar").map(|f| (f.clone(), c.station)))
        .ok_or_else(|| invalid("no capture has a lidar scan".into()))?;
    let (lidar, intensity) = read_scan(&root.join(&scan_file))?;
    let found = lidar_reflectors(&lidar, &intensity, &job.reflectors)?;
    tracing::info!("{} reflectors in {scan_file}", found.len());
    let (json, capture) = load_capture(root)?;
    let (capture, calibration) = calibrate(root, &m, job, capture)?;
    let guess = initial_guess(&m);
    let grid = imaging_grid(&found, guess.as_ref(), &capture, job);
    let mut registry = Registry::new();
    fusemap_radar_imager::register(&mut registry);
    // Peaks are found on the echoes' own amplitudes: back projection's spreading
    // compensation multiplies each voxel by `R_tx R_rx`, which tilts the 12 cm range lobe
    // and moved a reflector at 1.240 m to 1.256 m (measured); without it, 1.241 m.
    let mut params = toml::Table::new();
    if job.imager == "backprojection" {
        params.insert("compensate_spreading".into(), false.into());
    }
    let imager = registry.build::<RadarImagerRole>(&job.imager, &params)?;
    let t = Instant::now();
    let volume = imager.image(&capture, &grid)?;
    let image_seconds = t.elapsed().as_secs_f64();
    let peaks = radar_peaks(&volume, &job.peaks)?;
    tracing::info!("{} peaks in the image of {}", peaks.len(), json.display());
    let apexes: Vec<Point3<f64>> = found.iter().map(|r| r.apex).collect();
    let coarse: Vec<Point3<f64>> = peaks.iter().map(|p| p.position).collect();
    for r in &found {
        tracing::debug!(
            "lidar reflector {:?} ({} returns, {:?})",
            r.apex,
            r.points,
            r.method
        );
    }
    for p in &peaks {
        tracing::debug!("radar peak {:?} {:.1} dB", p.position, p.level_db);
    }
    let a = associate(&apexes, &coarse, guess.as_ref(), &job.association)
        .map_err(|e| invalid(format!("pairing reflectors with radar peaks: {e}")))?;
    let mut refined = coarse.clone();
    let mut levels: Vec<f64> = peaks.iter().map(|p| p.level_db).collect();
    for &(_, r) in &a.pairs {
        let fine = refine_peak(imager.as_ref(), &capture, &coarse[r], &job.peaks)?;
        (refined[r], levels[r]) = (fine.position, fine.level_db);
    }
    let lidar_seen: Vec<_> = found.iter().map(|r| (r.apex, r.sigma)).collect();
    let radar_seen: Vec<_> = refined.iter().map(|p| (*p, job.radar_sigma)).collect();
    let fit = |pairs: &[(usize, usize)]| fit_weighted(&lidar_seen, &radar_seen, pairs);
    let (transform, whitened_rms) = fit(&a.pairs)?;
    let rms_m = (a
        .pairs
        .iter()
        .map(|&(l, r)| (transform * refined[r] - apexes[l]).norm_squared())
        .sum::<f64>()
        / a.pairs.len() as f64)
        .sqrt();
    let truth = Truth::read(root, &m, scan_station);
    let pairs = a
        .pairs
        .iter()
        .map(|&(l, r)| {
            let others: Vec<(usize, usize)> =
                a.pairs.iter().copied().filter(|&(j, _)| j != l).collect();
            let leave_one_out_m = (others.len() >= 3)
                .then(|| fit(&others).ok())
                .flatten()
                .map(|(t, _)| (t * refined[r] - apexes[l]).norm());
            PairedReflector {
                lidar: apexes[l],
                lidar_points: found[l].points,
                radar: refined[r],
                radar_level_db: levels[r],
                residual_m: (transform * refined[r] - apexes[l]).norm(),
                leave_one_out_m,
                lidar_error_m: truth.as_ref().and_then(|t| t.lidar_error(&apexes[l])),
                radar_error_m: truth.as_ref().and_then(|t| t.radar_error(&refined[r])),
            }
        })
        .collect::<Vec<_>>();
    let truth_pose = truth_extrinsic(root, &m, "T_lidar_radar");
    let staging = crate::staging::Staging::new(out, "calibrate radar-lidar")?;
    let out = &staging.dir().to_path_buf();
    write_mips(out, &volume, "radar_")?;
    write_pairs(&out.join("reflectors.csv"), &pairs)?;
    write_extrinsic(&out.join("extrinsic.toml"), &m, &transform)?;
    let metrics = RadarLidarMetrics {
        lidar_reflectors: found.len(),
        radar_peaks: peaks.len(),
        calibration,
        grid_origin: grid.origin.coords.into(),
        grid_dims: grid.dims,
        voxel_m: grid.voxel,
        pairs,
        rms_m,
        whitened_rms,
        initial: guess.as_ref().map(PoseRecord::from),
        t_lidar_radar: PoseRecord::from(&transform),
        initial_error: truth_pose
            .zip(guess)
            .map(|(t, g)| PoseError::between(&g, &t)),
        error: truth_pose.map(|t| PoseError::between(&transform, &t)),
        image_seconds,
        seconds: start.elapsed().as_secs_f64(),
    };
    write_json(&out.join("metrics.json"), &metrics)?;
    staging.commit()?;
    Ok(metrics)
}

/// A scan's points and reflectivities (the `intensity` column, a KITTI scan's
/// `reflectance`, or zeros without either), from PCD, PLY or KITTI `.bin`.
fn read_scan(path: &Path) -> Result<(Vec<Point3<f64>>, Vec<f32>)> {
    let cloud = fusemap_io::read_cloud(path)?;
    let points: Vec<Point3<f64>> = cloud
        .positions()
        .iter()
        .map(|p| Point3::new(f64::from(p[0]), f64::from(p[1]), f64::from(p[2])))
        .collect();
    let intensity = match cloud.column("intensity").or(cloud.column("reflectance")) {
        Some(AttributeColumn::F32(v)) => v.clone(),
        _ => {
            tracing::warn!(
                "{}: no intensity column: no retroreflector can be told apart",
                path.display()
            );
            vec![0.0; points.len()]
        }
    };
    Ok((points, intensity))
}

/// The capture with its channel calibration applied, and where the calibration came from.
fn calibrate(
    root: &Path,
    m: &DatasetManifest,
    job: &RadarLidarJob,
    capture: SarCapture,
) -> Result<(SarCapture, String)> {
    let cal = if let Some(path) = &job.calibration {
        let text = fusemap_io::input_file::read_text(path)?;
        let cal: ChannelCalibration = serde_json::from_str(&text)
            .map_err(|e| PipelineError::Invalid(format!("{}: {e}", path.display())))?;
        Some((cal, path.display().to_string()))
    } else if let (Some(file), Some(reflector)) = (
        m.files.get("radar_calibration"),
        m.files.get("radar_calibration_reflector"),
    ) {
        let apex = read_reflector(&root.join(reflector))?;
        let (_, cal_capture) = load_capture(&root.join(file))?;
        Some((
            ChannelCalibration::estimate(&cal_capture, &apex)?,
            file.clone(),
        ))
    } else {
        None
    };
    match cal {
        Some((cal, from)) => Ok((cal.apply(&capture)?, from)),
        None => {
            tracing::warn!("no radar channel calibration: imaging uncalibrated channels");
            Ok((capture, "none".into()))
        }
    }
}

/// The `apex_m` of a calibration reflector file.
fn read_reflector(path: &Path) -> Result<Point3<f64>> {
    let text = fusemap_io::input_file::read_text(path)?;
    #[derive(serde::Deserialize)]
    struct File {
        apex_m: [f64; 3],
    }
    let f: File = toml::from_str(&text)
        .map_err(|e| PipelineError::Invalid(format!("{}: {e}", path.display())))?;
    Ok(Point3::from(f.apex_m))
}

/// `T_lidar_radar` from the manifest: the LiDAR's mounting and the radar's guess (or
/// mounting).
fn initial_guess(m: &DatasetManifest) -> Option<Pose> {
    let lidar = m.sensors.iter().find(|s| s.kind == "lidar")?;
    let t_head_lidar = lidar.extrinsic.or(lidar.initial_guess)?.to_pose()?;
    let radar = m.sensors.iter().find(|s| s.kind == "radar")?;
    let t_head_radar = radar.initial_guess.or(radar.extrinsic)?.to_pose()?;
    Some(t_head_lidar.inverse() * t_head_radar)
}

/// The box the radar images: around the reflectors moved into the radar frame by the guess,
/// widened by the margin; the capture's default grid without a guess or reflectors.
fn imaging_grid(
    found: &[LidarReflector],
    guess: Option<&Pose>,
    capture: &SarCapture,
    job: &RadarLidarJob,
) -> VoxelGrid {
    let Some(g) = guess.filter(|_| !found.is_empty()) else {
        return fusemap_radar_imager::grid::default_grid(capture);
    };
    let inv = g.inverse();
    let moved: Vec<Point3<f64>> = found.iter().map(|r| inv * r.apex).collect();
    let lo = moved
        .iter()
        .fold(Vector3::repeat(f64::MAX), |a, p| a.inf(&p.coords));
    let hi = moved
        .iter()
        .fold(Vector3::repeat(f64::MIN), |a, p| a.sup(&p.coords));
    let (lo, hi) = (lo.add_scalar(-job.margin_m), hi.add_scalar(job.margin_m));
    VoxelGrid {
        origin: Point3::from(lo),
        voxel: job.voxel_m,
        dims: [0, 1, 2].map(|k| ((hi[k] - lo[k]) / job.voxel_m).ceil() as usize + 1),
    }
}

/// A peak found on the coarse image, refined in two steps: re-imaged on a 6 mm grid 6 cm each
/// way (a coarse peak is up to 4 cm off along the broad range lobe), then on a 1.5 mm grid
/// 9 mm each way, each centred on the last step's peak.
fn refine_peak(
    imager: &dyn RadarImager,
    capture: &SarCapture,
    at: &Point3<f64>,
    settings: &PeakSettings,
) -> Result<RadarPeak> {
    let mut peak = RadarPeak {
        position: *at,
        level_db: f64::NAN,
    };
    for (voxel, half) in [(0.006, 10usize), (0.0015, 10)] {
        let grid = VoxelGrid {
            origin: peak.position - Vector3::repeat(half as f64 * voxel),
            voxel,
            dims: [2 * half + 1; 3],
        };
        let volume = imager.image(capture, &grid)?;
        let one = PeakSettings {
            max_peaks: 1,
            ..*settings
        };
        peak = radar_peaks(&volume, &one)?
            .into_iter()
            .next()
            .ok_or_else(|| {
                PipelineError::Invalid(format!(
                    "the radar peak near {:.3}, {:.3}, {:.3} has no maximum inside its fine image",
                    at.x, at.y, at.z
                ))
            })?;
    }
    Ok(peak)
}

/// The dataset's truth: reflector apexes and both sensors' poses.
struct Truth {
    apexes: Vec<Point3<f64>>,
    t_map_lidar: Pose,
    t_map_radar: Pose,
}

impl Truth {
    fn read(root: &Path, m: &DatasetManifest, station: usize) -> Option<Truth> {
        let text = std::fs::read_to_string(root.join(m.truth.get("corner_reflectors")?)).ok()?;
        let apexes = text
            .lines()
            .filter(|l| !l.starts_with('#') && !l.starts_with("id"))
            .filter_map(|l| {
                let v: Vec<f64> = csv_fields(l)
                    .iter()
                    .filter_map(|x| x.parse().ok())
                    .collect();
                (v.len() >= 4).then(|| Point3::new(v[1], v[2], v[3]))
            })
            .collect();
        // Pose `k` (or the last) of a truth trajectory.
        let pose = |key: &str, k: usize| {
            let t = fusemap_io::tum::read_tum(&root.join(m.truth.get(key)?)).ok()?;
            let samples = t.samples();
            samples
                .get(k.min(samples.len().saturating_sub(1)))
                .map(|s| s.pose)
        };
        Some(Truth {
            apexes,
            t_map_lidar: pose("lidar_poses", station)?,
            t_map_radar: pose("radar_scan_000_poses", 0)?,
        })
    }

    /// Distance from a LiDAR apex to the nearest true apex.
    fn lidar_error(&self, p: &Point3<f64>) -> Option<f64> {
        self.nearest(&(self.t_map_lidar * p))
    }

    /// Distance from a radar peak to the nearest true apex.
    fn radar_error(&self, p: &Point3<f64>) -> Option<f64> {
        self.nearest(&(self.t_map_radar * p))
    }

    fn nearest(&self, p: &Point3<f64>) -> Option<f64> {
        self.apexes
            .iter()
            .map(|a| (a - p).norm())
            .min_by(f64::total_cmp)
    }
}

/// `reflectors.csv`: one row per pair.
fn write_pairs(path: &Path, pairs: &[PairedReflector]) -> Result<()> {
    let mut text = String::from(
        "# reflector pairs: LiDAR apex (LiDAR frame), refined radar peak (radar frame), metres\n\
         lidar_x,lidar_y,lidar_z,lidar_points,radar_x,radar_y,radar_z,radar_db,residual_m,leave_one_out_m\n",
    );
    for p in pairs {
        text += &format!(
            "{:.5},{:.5},{:.5},{},{:.5},{:.5},{:.5},{:.1},{:.5},{}\n",
            p.lidar.x,
            p.lidar.y,
            p.lidar.z,
            p.lidar_points,
            p.radar.x,
            p.radar.y,
            p.radar.z,
            p.radar_level_db,
            p.residual_m,
            p.leave_one_out_m
                .map_or(String::new(), |v| format!("{v:.5}"))
        );
    }
    crate::outputs::write_text(path, &text)
}

/// Writes `T_lidar_radar` and the radar's `T_head_radar` that follows from the LiDAR's
/// mounting.
fn write_extrinsic(path: &Path, m: &DatasetManifest, t_lidar_radar: &Pose) -> Result<()> {
    #[derive(Serialize)]
    #[allow(non_snake_case)]
    struct Extrinsic {
        T_lidar_radar: PoseRecord,
        #[serde(skip_serializing_if = "Option::is_none")]
        T_head_radar: Option<PoseRecord>,
    }
    let t_head_lidar = m
        .sensors
        .iter()
        .find(|s| s.kind == "lidar")
        .and_then(|s| s.extrinsic.or(s.initial_guess))
        .and_then(|r| r.to_pose());
    write_toml(
        path,
        &Extrinsic {
            T_lidar_radar: PoseRecord::from(t_lidar_radar),
            T_head_radar: t_head_lidar.map(|l| PoseRecord::from(&(l * t_lidar_radar))),
        },
    )
}
