//! The radar jobs behind `fusemap radar image`, `fusemap radar calibrate` and `fusemap radar
//! detect`: load a capture (a dataset directory, or a capture's JSON description naming its
//! `.bin` or `.npy`), run an imager from the registry or the frame detector, and write the
//! volume, pictures, points or detections, and metrics.

use crate::frame_input::FrameInput;
use crate::outputs::write_json;
use crate::ti_frames::TiOptions;
use crate::{PipelineError, Result};
use fusemap_core::Registry;
use fusemap_core::plugin::{RadarImagerRole, RadarVolume, VoxelGrid};
use fusemap_core::radar::{CubeLayout, FrameCapture, RadarScan, SarCapture};
use fusemap_radar_imager::calibration::ChannelCalibration;
use fusemap_radar_imager::cfar::Threshold;
use fusemap_radar_imager::detect::detect;
use fusemap_radar_imager::frame_detect::{AngleChoice, FrameDetector};
use fusemap_radar_imager::mip::{Plane, heat_map, project, range_doppler_map, render};
use fusemap_radar_imager::range_azimuth_peaks::MapDetector;
use fusemap_radar_imager::range_doppler::RangeDoppler;
use nalgebra::Point3;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The capture description a path stands for: itself if it is a `.json`, else the first
/// `radar_scan_*` capture of the dataset directory's `dataset.toml`.
pub fn capture_path(input: &Path) -> Result<PathBuf> {
    if input.is_dir() {
        let manifest = fusemap_io::manifest::read_manifest(&input.join("dataset.toml"))?;
        let found = manifest
            .captures
            .iter()
            .flat_map(|c| c.files.iter())
            .filter(|(k, v)| k.starts_with("radar_scan_") && v.ends_with(".json"))
            .map(|(_, v)| input.join(v))
            .next();
        return found.ok_or_else(|| {
            PipelineError::Invalid(format!(
                "{}: the dataset has no radar scan capture",
                input.display()
            ))
        });
    }
    Ok(input.to_path_buf())
}

/// Whether `input` holds frames of chirp loops (a dataset with raw frames and no SAR scan, or
/// a description whose cube is [`CubeLayout::Frames`]) rather than a SAR scan.
pub fn holds_frames(input: &Path) -> Result<bool> {
    if input.is_dir() {
        return Ok(capture_path(input).is_err() && frame_capture_paths(input).is_ok());
    }
    let text = fusemap_io::input_file::read_text(input)?;
    let desc: fusemap_io::dca1000::CaptureDescription = serde_json::from_str(&text)
        .map_err(|e| PipelineError::Invalid(format!("{}: {e}", input.display())))?;
    Ok(matches!(desc.layout, CubeLayout::Frames { .. }))
}

/// Loads the SAR capture `input` stands for (see [`capture_path`]) and checks it; returns the
/// description's path with it.
pub fn load_capture(input: &Path) -> Result<(PathBuf, SarCapture)> {
    let json = capture_path(input)?;
    let (desc, cube) = fusemap_io::dca1000::read_dca1000(&json)?;
    let capture = SarCapture {
        chirp: desc.chirp,
        array: desc.array,
        aperture: desc.aperture,
        cube,
    };
    capture
        .validate()
        .map_err(|e| PipelineError::Invalid(format!("{}: {e}", json.display())))?;
    Ok((json, capture))
}

/// What `radar image` measured.
#[derive(Debug, Clone, Serialize)]
pub struct ImageMetrics {
    pub imager: String,
    pub capture: String,
    pub channels: usize,
    pub samples: usize,
    pub grid_origin: [f64; 3],
    pub voxel_m: f64,
    pub grid_dims: [usize; 3],
    pub image_seconds: f64,
    pub points: usize,
    pub peak_position: Option<[f32; 3]>,
    pub peak_intensity_db: Option<f32>,
    pub outputs: Vec<String>,
}

/// Images `input` with the registered imager `name` onto `grid` (default: the capture's
/// default grid), after applying `calibration` if given, and writes into `out`: `volume.npy`
/// (complex64, shape `[z][y][x]`) with `volume.json`, `mip_xy.png`, `mip_xz.png`, `mip_yz.png`
/// (and `range_azimuth.png` for that imager), `points.ply`, `points.pcd` and `metrics.json`.
pub fn image(
    input: &Path,
    name: &str,
    params: &toml::Table,
    grid: Option<VoxelGrid>,
    calibration: Option<&Path>,
    out: &Path,
) -> Result<ImageMetrics> {
    let (json, mut capture) = load_capture(input)?;
    if let Some(cal) = calibration {
        let text = fusemap_io::input_file::read_text(cal)?;
        let c: ChannelCalibration = serde_json::from_str(&text)
            .map_err(|e| PipelineError::Invalid(format!("{}: {e}", cal.display())))?;
        capture = c.apply(&capture)?;
    }
    let grid = grid.unwrap_or_else(|| fusemap_radar_imager::grid::default_grid(&capture));
    let mut registry = Registry::new();
    fusemap_radar_imager::register(&mut registry);
    let imager = registry.build::<RadarImagerRole>(name, params)?;
    let staging = crate::staging::Staging::new(out, "radar image")?;
    let out = &staging.dir().to_path_buf();
    let start = Instant::now();
    let volume = imager.image(&capture, &grid)?;
    let seconds = start.elapsed().as_secs_f64();
    let [nx, ny, nz] = grid.dims;
    let mut outputs = vec!["volume.npy".to_owned(), "volume.json".to_owned()];
    fusemap_io::npy::write_npy_complex(&out.join("volume.npy"), &[nz, ny, nx], volume.data())?;
    #[derive(Serialize)]
    struct GridJson {
        origin_m: [f64; 3],
        voxel_m: f64,
        dims_xyz: [usize; 3],
        layout: &'static str,
        frame: &'static str,
    }
    write_json(
        &out.join("volume.json"),
        &GridJson {
            origin_m: grid.origin.coords.into(),
            voxel_m: grid.voxel,
            dims_xyz: grid.dims,
            layout: "npy shape [z][y][x], x fastest; voxel (i, j, k) at origin + (i, j, k) * voxel",
            frame: "radar at the first scan position (x boresight, y left, z up)",
        },
    )?;
    outputs.extend(write_mips(out, &volume, "")?);
    let points = if name == "range-azimuth" {
        // Seed 000 detects on the map itself: CFAR on the volume resampled from it would take
        // a target's wide azimuth lobe for its noise.
        let ra = fusemap_radar_imager::range_azimuth::RangeAzimuth::from_params(params)?;
        let map = fusemap_radar_imager::range_azimuth::range_azimuth_map(
            &capture,
            0,
            ra.angle_bins,
            ra.window,
        )?;
        fusemap_io::png::write_png(
            &out.join("range_azimuth.png"),
            &render(&heat_map(&map), 40.0)?,
        )?;
        outputs.push("range_azimuth.png".into());
        let peaks = MapDetector::from_params(params)?.detect(&map)?;
        let power: Vec<f32> = peaks.iter().map(|p| p.power).collect();
        let db = peaks.iter().map(|p| p.intensity_db()).collect();
        let z = capture.aperture.positions[0].z as f32;
        fusemap_core::PointCloud::new(
            peaks
                .iter()
                .map(|p| [p.peak.x as f32, p.peak.y as f32, z])
                .collect(),
            "radar",
            0,
        )
        .with_column("intensity", fusemap_core::AttributeColumn::F32(power))?
        .with_column("intensity_db", fusemap_core::AttributeColumn::F32(db))?
    } else {
        // The CFAR guard spans the range main lobe (c / 2B, the widest of the point
        // response's lobes), so a target's own lobe does not raise its noise estimate.
        let lobe = (capture.chirp.range_resolution_m() / grid.voxel).ceil() as usize;
        let threshold = Threshold::CellAveraging {
            guard: lobe.clamp(1, 12),
            train: lobe.clamp(3, 12),
            pfa: 1e-4,
        };
        detect(&volume, threshold, 10_000)?
    };
    let view = fusemap_io::CloudView::from(&points);
    fusemap_io::ply::write_ply(&out.join("points.ply"), &view)?;
    fusemap_io::pcd::write_pcd(
        &out.join("points.pcd"),
        &view,
        fusemap_io::pcd::PcdEncoding::Binary,
    )?;
    outputs.extend([
        "points.ply".into(),
        "points.pcd".into(),
        "metrics.json".into(),
    ]);
    let db = match points.column("intensity_db") {
        Some(fusemap_core::AttributeColumn::F32(v)) => v.first().copied(),
        _ => None,
    };
    let metrics = ImageMetrics {
        imager: name.to_owned(),
        capture: json.display().to_string(),
        channels: capture.aperture.positions.len()
            * capture.array.tx.len()
            * capture.array.rx.len(),
        samples: capture.chirp.samples,
        grid_origin: grid.origin.coords.into(),
        voxel_m: grid.voxel,
        grid_dims: grid.dims,
        image_seconds: seconds,
        points: points.len(),
        peak_position: points.positions().first().copied(),
        peak_intensity_db: db,
        outputs,
    };
    write_json(&out.join("metrics.json"), &metrics)?;
    staging.commit()?;
    Ok(metrics)
}

/// Writes the volume's maximum-intensity projections as `{prefix}mip_xy.png`, `_xz` and
/// `_yz` (dB, 40 dB range) into `out`; returns their names.
pub fn write_mips(out: &Path, volume: &RadarVolume, prefix: &str) -> Result<Vec<String>> {
    let mut names = Vec::new();
    for plane in [Plane::Xy, Plane::Xz, Plane::Yz] {
        let f = format!("{prefix}mip_{}.png", plane.name());
        fusemap_io::png::write_png(&out.join(&f), &render(&project(volume, plane), 40.0)?)?;
        names.push(f);
    }
    Ok(names)
}

/// Estimates the channel calibration of a reflector capture and writes it as JSON to `out`.
pub fn calibrate(input: &Path, reflector: Point3<f64>, out: &Path) -> Result<ChannelCalibration> {
    let (_, capture) = load_capture(input)?;
    let cal = ChannelCalibration::estimate(&capture, &reflector)?;
    write_json(out, &cal)?;
    Ok(cal)
}

/// The frame captures `input` stands for: itself if it is a `.json`, else every `radar_raw_*`
/// description of the dataset directory's `dataset.toml`, in name order.
pub fn frame_capture_paths(input: &Path) -> Result<Vec<PathBuf>> {
    if !input.is_dir() {
        return Ok(vec![input.to_path_buf()]);
    }
    let manifest = fusemap_io::manifest::read_manifest(&input.join("dataset.toml"))?;
    let found: Vec<PathBuf> = manifest
        .files
        .iter()
        .filter(|(k, v)| k.starts_with("radar_raw_") && v.ends_with(".json"))
        .map(|(_, v)| input.join(v))
        .collect();
    if found.is_empty() {
        return Err(PipelineError::Invalid(format!(
            "{}: the dataset has no raw radar frames (radar_raw_* files)",
            input.display()
        )));
    }
    Ok(found)
}

/// Loads and checks a frame capture from its JSON description.
pub fn load_frames(json: &Path) -> Result<FrameCapture> {
    let (desc, cube) = fusemap_io::dca1000::read_dca1000(json)?;
    let capture = FrameCapture {
        chirp: desc.chirp,
        array: desc.array,
        cube,
        stamp_ns: desc.stamp_ns,
        frame_period_s: desc.frame_period_s,
    };
    capture
        .validate()
        .map_err(|e| PipelineError::Invalid(format!("{}: {e}", json.display())))?;
    Ok(capture)
}

/// The detections of every frame of the captures at `paths`, in order, and the seconds the
/// detector took (range-Doppler, CFAR, angles); `each(k, range_doppler, scan)` sees frame `k`
/// as it is done.
pub fn detect_scans(
    paths: &[PathBuf],
    detector: &FrameDetector,
    mut each: impl FnMut(usize, &RangeDoppler, &RadarScan) -> Result<()>,
) -> Result<(Vec<RadarScan>, f64)> {
    let mut scans = Vec::new();
    let mut seconds = 0.0;
    for json in paths {
        let capture = load_frames(json)?;
        seconds += detect_capture(&capture, detector, &mut scans, &mut each)
            .map_err(|e| crate::frame_input::in_capture(json, e))?;
    }
    Ok((scans, seconds))
}

/// Appends the detections of every frame of `capture` to `scans` (see [`detect_scans`]);
/// returns the detector's seconds.
fn detect_capture(
    capture: &FrameCapture,
    detector: &FrameDetector,
    scans: &mut Vec<RadarScan>,
    each: &mut impl FnMut(usize, &RangeDoppler, &RadarScan) -> Result<()>,
) -> Result<f64> {
    let angles = detector.angle_estimator(capture)?;
    let mut seconds = 0.0;
    for frame in 0..capture.cube.layout().shape()[0] {
        let start = Instant::now();
        let rd = detector.range_doppler(capture, frame)?;
        let scan = detector.detect_in(&rd, &angles, capture, frame)?;
        seconds += start.elapsed().as_secs_f64();
        each(scans.len(), &rd, &scan)?;
        scans.push(scan);
    }
    Ok(seconds)
}

/// What `radar detect` measured.
#[derive(Debug, Clone, Serialize)]
pub struct DetectMetrics {
    pub captures: Vec<String>,
    /// The `.cfg` a raw capture was read with, the board whose layout was used and a `.npy`'s
    /// axis order.
    pub cfg: Option<String>,
    pub device: Option<String>,
    pub axis_order: Option<String>,
    /// What reading had to judge (dropped bytes, unwrapped samples, an ambiguous order).
    pub warnings: Vec<String>,
    pub frames: usize,
    pub detections: usize,
    pub angle: String,
    /// Mean processing time per frame (range-Doppler, CFAR, angles), seconds.
    pub seconds_per_frame: f64,
    pub outputs: Vec<String>,
}

/// Detects every frame of the captures `input` stands for (see [`frame_capture_paths`]; with
/// `ti`, the one `.bin` or `.npy` read by its `.cfg`, see [`load_ti_frames`]) and writes into
/// `out`: `frame_NNNN.csv` per frame (the dataset's detection CSV format), `detections.mcap`
/// with all of them, `range_doppler.png` of the first frame and `metrics.json`.
pub fn detect_frames(
    input: &Path,
    ti: Option<&TiOptions>,
    params: &toml::Table,
    out: &Path,
) -> Result<DetectMetrics> {
    let detector = FrameDetector::from_params(params)?;
    let frames = FrameInput::open(input, ti)?;
    let staging = crate::staging::Staging::new(out, "radar detect")?;
    let out = &staging.dir().to_path_buf();
    let mut outputs = Vec::new();
    let mut each = |k: usize, rd: &RangeDoppler, scan: &RadarScan| -> Result<()> {
        if k == 0 {
            let png = render(&range_doppler_map(rd), 50.0)?;
            fusemap_io::png::write_png(&out.join("range_doppler.png"), &png)?;
            outputs.push("range_doppler.png".to_owned());
        }
        let name = format!("frame_{k:04}.csv");
        fusemap_io::radar_scans::write_scan_csv(&out.join(&name), scan)?;
        outputs.push(name);
        Ok(())
    };
    let (mut scans, mut seconds) = (Vec::new(), 0.0);
    frames.for_each(|capture| {
        seconds += detect_capture(capture, &detector, &mut scans, &mut each)?;
        Ok(())
    })?;
    fusemap_io::radar_scans::write_scans_mcap(&out.join("detections.mcap"), &scans)?;
    outputs.extend(["detections.mcap".to_owned(), "metrics.json".to_owned()]);
    let metrics = DetectMetrics {
        captures: frames.names(),
        cfg: ti.map(|t| t.cfg.display().to_string()),
        device: frames.raw.as_ref().map(|t| t.device.clone()),
        axis_order: frames.raw.as_ref().and_then(|t| t.order.clone()),
        warnings: frames.raw.map(|t| t.warnings).unwrap_or_default(),
        frames: scans.len(),
        detections: scans.iter().map(|s| s.detections.len()).sum(),
        angle: match detector.angle {
            AngleChoice::Fft { .. } => "fft".into(),
            AngleChoice::Amp { .. } => "cs-amp".into(),
        },
        seconds_per_frame: seconds / scans.len().max(1) as f64,
        outputs,
    };
    write_json(&out.join("metrics.json"), &metrics)?;
    staging.commit()?;
    Ok(metrics)
}
