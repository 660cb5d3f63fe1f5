//! `radar image --imager range-azimuth` on frame captures: seed 000's pipeline on every frame
//! (range FFT, azimuth FFT of the azimuth row zero-padded to `angle_bins`, intensity averaged
//! over the frame's chirp loops, CFAR and bicubic peaks), for a dataset's raw frames, a frame
//! capture's JSON, or a TI `.bin`/`.npy` with its `.cfg`.

use crate::Result;
use crate::frame_input::FrameInput;
use crate::outputs::{write_json, write_text};
use crate::ti_frames::TiOptions;
use fusemap_core::AttributeColumn;
use fusemap_core::PointCloud;
use fusemap_core::radar::FrameCapture;
use fusemap_radar_imager::mip::{heat_map, render};
use fusemap_radar_imager::range_azimuth::{FrameMaps, RangeAzimuth};
use fusemap_radar_imager::range_azimuth_peaks::{MapDetector, MapPeak};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

/// What range-azimuth imaging of frames measured.
#[derive(Debug, Clone, Serialize)]
pub struct FrameImageMetrics {
    pub imager: String,
    pub captures: Vec<String>,
    /// The `.cfg` and board of a TI capture.
    pub cfg: Option<String>,
    pub device: Option<String>,
    pub frames: usize,
    /// Peaks found, and in each frame.
    pub peaks: usize,
    pub peaks_per_frame: Vec<usize>,
    /// Mean time a frame (maps of its loops, averaging, detection), seconds.
    pub seconds_per_frame: f64,
    pub warnings: Vec<String>,
    pub outputs: Vec<String>,
}

/// One peak with the frame and time it belongs to.
struct FramePeak {
    frame: usize,
    stamp_ns: u64,
    peak: MapPeak,
}

/// Images and detects every frame of the captures `input` stands for and writes into `out`:
/// `range_azimuth.png` (the first frame's map, 40 dB), `peaks.csv` (frame, stamp, range,
/// azimuth, x, y, intensity of every peak), `points.ply` (the peaks in the radar's x-y plane,
/// elevation not resolved, with `intensity_db` and `frame`) and `metrics.json`.
pub fn image_frames(
    input: &Path,
    ti: Option<&TiOptions>,
    params: &toml::Table,
    out: &Path,
) -> Result<FrameImageMetrics> {
    let ra = RangeAzimuth::from_params(params)?;
    let detector = MapDetector::from_params(params)?;
    let input = FrameInput::open(input, ti)?;
    let staging = crate::staging::Staging::new(out, "radar image")?;
    let out = &staging.dir().to_path_buf();
    let mut outputs = Vec::new();
    let mut found: Vec<FramePeak> = Vec::new();
    let mut per_frame = Vec::new();
    let mut seconds = 0.0;
    let mut each = |capture: &FrameCapture| -> Result<()> {
        let maps = FrameMaps::new(capture, ra.angle_bins, ra.window)?;
        for f in 0..capture.cube.layout().shape()[0] {
            let start = Instant::now();
            let map = maps.map(f)?;
            let peaks = detector.detect(&map)?;
            seconds += start.elapsed().as_secs_f64();
            if per_frame.is_empty() {
                let png = render(&heat_map(&map), 40.0)?;
                fusemap_io::png::write_png(&out.join("range_azimuth.png"), &png)?;
                outputs.push("range_azimuth.png".to_owned());
            }
            let stamp_ns = capture.frame_stamp_ns(f);
            per_frame.push(peaks.len());
            let frame = per_frame.len() - 1;
            found.extend(peaks.into_iter().map(|peak| FramePeak {
                frame,
                stamp_ns,
                peak,
            }));
        }
        Ok(())
    };
    input.for_each(&mut each)?;
    write_peaks_csv(&out.join("peaks.csv"), &found)?;
    write_points(&out.join("points.ply"), &found)?;
    outputs.extend(["peaks.csv", "points.ply", "metrics.json"].map(String::from));
    let frames = per_frame.len();
    let metrics = FrameImageMetrics {
        imager: "range-azimuth".into(),
        captures: input.names(),
        cfg: ti.map(|t| t.cfg.display().to_string()),
        device: input.raw.as_ref().map(|t| t.device.clone()),
        frames,
        peaks: found.len(),
        peaks_per_frame: per_frame,
        seconds_per_frame: seconds / frames.max(1) as f64,
        warnings: input.raw.map(|t| t.warnings).unwrap_or_default(),
        outputs,
    };
    write_json(&out.join("metrics.json"), &metrics)?;
    staging.commit()?;
    Ok(metrics)
}

fn write_peaks_csv(path: &Path, peaks: &[FramePeak]) -> Result<()> {
    let mut text = String::from("frame,stamp_ns,range_m,azimuth_deg,x_m,y_m,intensity_db\n");
    for p in peaks {
        let m = &p.peak.peak;
        let _ = writeln!(
            text,
            "{},{},{:.4},{:.3},{:.4},{:.4},{:.2}",
            p.frame,
            p.stamp_ns,
            m.range,
            m.azimuth.to_degrees(),
            m.x,
            m.y,
            p.peak.intensity_db()
        );
    }
    write_text(path, &text)
}

fn write_points(path: &Path, peaks: &[FramePeak]) -> Result<()> {
    let positions = peaks
        .iter()
        .map(|p| [p.peak.peak.x as f32, p.peak.peak.y as f32, 0.0])
        .collect();
    let db = peaks.iter().map(|p| p.peak.intensity_db()).collect();
    let frame = peaks.iter().map(|p| p.frame as u32).collect();
    let cloud = PointCloud::new(positions, "radar", 0)
        .with_column("intensity_db", AttributeColumn::F32(db))?
        .with_column("frame", AttributeColumn::U32(frame))?;
    fusemap_io::ply::write_ply(path, &fusemap_io::CloudView::from(&cloud))?;
    Ok(())
}
