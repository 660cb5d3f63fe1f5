//! The radar layer of the map (seed 002, section 7.1). Each SAR capture is imaged by the
//! configured imager on a grid that spans the map in front of the radar, at the voxels within
//! `attach_radius_m` of a map point only (the shell around the map's surfaces: the only voxels
//! a map point can take its return from; back projection then costs in proportion to the
//! room's surface, not its volume). A voxel's power is
//! `|I(p)|^2 / K^2`, with `K` the number of (scan position, TX-RX pair) contributions the image
//! sums, so that with the imager's spreading compensation it is proportional to the radar cross
//! section in the voxel whatever the aperture (in the radar's own, uncalibrated units), and
//! curves from different runs and scan lengths compare. Every voxel within `dynamic_range_db`
//! of the map's strongest return becomes a radar point, moved into the map frame by
//! `T_map_head T_head_radar` (the radar frame is the radar at its first scan position). Each
//! map point takes the strongest radar point within `attach_radius_m` (a
//! kiddo radius search) and the incidence angle between its normal and the line of sight
//! from the aperture's centre; every (scan, point) pair is also kept as a sample for the
//! scattering curves, so several radar positions fuse into one curve per material.

use super::config::RadarConfig;
use super::stations::Stations;
use crate::assembly::neighbours::Neighbours;
use crate::radar_job::load_capture;
use crate::{PipelineError, Result};
use fusemap_core::plugin::{RadarImager, RadarImagerRole, VoxelGrid};
use fusemap_core::{MapPoints, Pose, RadarReturns, Registry};
use fusemap_io::manifest::DatasetManifest;
use nalgebra::{Point3, Vector3};
use rayon::prelude::*;
use serde::Serialize;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

/// Voxels a scan's grid may hold; a larger map coarsens the grid to fit.
const MAX_GRID_VOXELS: usize = 4_000_000;

/// One imaged scan.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScanStats {
    pub station: usize,
    pub capture: String,
    pub grid_dims: [usize; 3],
    pub voxel_m: f64,
    /// The grid's voxels near the map, the ones imaged.
    pub imaged_voxels: usize,
    pub image_seconds: f64,
    /// Voxels kept as radar points, and the map points they reached.
    pub radar_points: usize,
    pub map_points_reached: usize,
}

/// One radar observation of a map point: its material, incidence angle (radians) and
/// intensity (linear voxel power per unit coherent gain, as the module notes say).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    pub point: usize,
    pub incidence: f64,
    pub intensity: f64,
}

/// What the layer did.
#[derive(Debug, Clone, PartialEq, Serialize, Default)]
pub struct RadarStats {
    pub scans: Vec<ScanStats>,
    /// Map points with a radar return.
    pub points_with_return: usize,
    /// The scans' maximum-intensity projections, PNG files in the plots folder.
    pub mips: Vec<String>,
    /// What the layer changed from the configuration (a voxel raised to bound the grid).
    pub warnings: Vec<String>,
}

/// An imaged scan: its grid and pose, each voxel's linear power, and the aperture centre (map
/// frame). Voxels are placed only once the map's strongest return says which are kept.
struct Imaged {
    stats: ScanStats,
    /// The returns' name (`scan_000` for the capture file `radar_scan_000`) and capture time.
    name: String,
    stamp_ns: u64,
    grid: VoxelGrid,
    t_map_radar: Pose,
    power: Vec<f32>,
    centre: Point3<f64>,
}

/// `T_head_radar` from the dataset: its extrinsic, else its initial guess (the corner-reflector
/// calibration that estimates it runs on its own, `fusemap calibrate radar-lidar`).
pub fn radar_extrinsic(m: &DatasetManifest) -> Option<Pose> {
    let s = m.sensors.iter().find(|s| s.kind == "radar")?;
    s.extrinsic.or(s.initial_guess).and_then(|r| r.to_pose())
}

/// Whether `q` (radar frame) lies in the beam: at least 0.3 m ahead, within `max_range_m` and
/// inside the `fov_deg` cone about `+x`.
pub fn in_beam(q: &Point3<f64>, cfg: &RadarConfig) -> bool {
    let r = q.coords.norm();
    q.x >= 0.3 && r <= cfg.max_range_m && q.x >= r * (0.5 * cfg.fov_deg).to_radians().cos()
}

/// The grid over the map points in the beam ([`in_beam`]), padded by one voxel; `None` when
/// none are.
fn grid_over(points: &[[f32; 3]], t_radar_map: &Pose, cfg: &RadarConfig) -> Option<VoxelGrid> {
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    for p in points {
        let q = t_radar_map * Point3::from(p.map(f64::from));
        if in_beam(&q, cfg) {
            lo = lo.inf(&q.coords);
            hi = hi.sup(&q.coords);
        }
    }
    if !lo.x.is_finite() {
        return None;
    }
    let mut voxel = cfg.voxel_m;
    loop {
        let pad = Vector3::repeat(voxel);
        let (a, b) = (lo - pad, hi + pad);
        let dims = [0, 1, 2].map(|k| ((b[k] - a[k]) / voxel).ceil() as usize + 1);
        if dims.iter().product::<usize>() <= MAX_GRID_VOXELS {
            return Some(VoxelGrid {
                origin: a.into(),
                voxel,
                dims,
            });
        }
        voxel *= 1.25;
    }
}

/// The voxels of `grid` (indices, ascending) whose centres lie within `radius` of a map point in
/// the beam. The margin of a millimetre keeps a voxel at the radius itself, which the
/// attachment's f32 search may still reach.
pub fn voxels_near(
    points: &[[f32; 3]],
    t_radar_map: &Pose,
    grid: &VoxelGrid,
    radius: f64,
    cfg: &RadarConfig,
) -> Vec<usize> {
    let [nx, ny, nz] = grid.dims;
    let near: Vec<AtomicBool> = (0..nx * ny * nz).map(|_| AtomicBool::new(false)).collect();
    let r = radius + 1e-3;
    let reach = (r / grid.voxel).ceil() as i64;
    let span = |c: f64, n: usize| {
        let c = c.round() as i64;
        (c - reach).max(0)..=(c + reach).min(n as i64 - 1)
    };
    points.par_iter().for_each(|p| {
        let q = t_radar_map * Point3::from(p.map(f64::from));
        if !in_beam(&q, cfg) {
            return;
        }
        let c = (q - grid.origin) / grid.voxel;
        for k in span(c.z, nz) {
            for j in span(c.y, ny) {
                for i in span(c.x, nx) {
                    let (i, j, k) = (i as usize, j as usize, k as usize);
                    if (grid.centre(i, j, k) - q).norm() <= r {
                        near[i + nx * (j + ny * k)].store(true, Ordering::Relaxed);
                    }
                }
            }
        }
    });
    (0..near.len())
        .filter(|&i| near[i].load(Ordering::Relaxed))
        .collect()
}

/// Where voxel `i` of `grid` lies in the map frame.
fn voxel_position(grid: &VoxelGrid, t_map_radar: &Pose, i: usize) -> [f32; 3] {
    let q = t_map_radar * grid.centre_at(i);
    [q.x as f32, q.y as f32, q.z as f32]
}

/// What the layer made: its statistics, every (scan, point) sample for the scattering curves,
/// and each scan's kept voxels as radar returns in the map frame.
pub struct RadarLayer {
    pub stats: RadarStats,
    pub samples: Vec<Sample>,
    pub returns: Vec<RadarReturns>,
}

/// The configured imager, built from its registry name and parameters: the room job builds it
/// before any work, so an unknown name or a bad parameter is refused at once.
pub fn radar_imager(cfg: &RadarConfig) -> Result<Box<dyn RadarImager>> {
    let mut registry = Registry::new();
    fusemap_radar_imager::register(&mut registry);
    Ok(registry.build::<RadarImagerRole>(&cfg.imager, &cfg.params)?)
}

/// Images every radar scan of the dataset (at a LiDAR station or at a radar-only capture,
/// placed by [`Stations::t_map_head_of`]), writes its MIPs into `plots`, and attaches the
/// returns to `points`.
#[allow(clippy::too_many_arguments)]
pub fn attach_radar(
    root: &Path,
    m: &DatasetManifest,
    stations: &Stations,
    points: &mut MapPoints,
    cfg: &RadarConfig,
    imager: &dyn RadarImager,
    t_head_radar: &Pose,
    plots: &Path,
) -> Result<RadarLayer> {
    crate::outputs::create_dir(plots)?;
    let mut mips = Vec::new();
    let mut warnings = Vec::new();
    let mut imaged = Vec::new();
    for (capture, c) in m.captures.iter().enumerate() {
        let scans = c
            .files
            .iter()
            .filter(|(k, v)| k.starts_with("radar_scan_") && v.ends_with(".json"));
        for (key, rel) in scans {
            let Some(t_map_head) = stations.t_map_head_of(capture) else {
                continue;
            };
            let (json, radar) = load_capture(&root.join(rel))?;
            let t_map_radar = t_map_head * t_head_radar;
            let t_radar_map = t_map_radar.inverse();
            let Some(grid) = grid_over(points.positions(), &t_radar_map, cfg) else {
                tracing::warn!(
                    "{}: no map point lies in front of the radar",
                    json.display()
                );
                continue;
            };
            if grid.voxel > cfg.voxel_m {
                let note = format!(
                    "{}: radar.voxel_m = {} m raised to {:.4} m to keep the grid within \
                     {MAX_GRID_VOXELS} voxels",
                    json.display(),
                    cfg.voxel_m,
                    grid.voxel
                );
                tracing::warn!("{note}");
                warnings.push(note);
            }
            let near = voxels_near(
                points.positions(),
                &t_radar_map,
                &grid,
                cfg.attach_radius_m,
                cfg,
            );
            let start = std::time::Instant::now();
            let volume = imager.image_voxels(&radar, &grid, &near)?;
            let image_seconds = start.elapsed().as_secs_f64();
            let prefix = format!("radar_{:03}_", c.station);
            mips.extend(crate::radar_job::write_mips(plots, &volume, &prefix)?);
            let looks =
                (radar.aperture.positions.len() * radar.array.tx.len() * radar.array.rx.len())
                    .max(1) as f32;
            let power: Vec<f32> = volume
                .data()
                .par_iter()
                .map(|v| (v / looks).norm_sqr())
                .collect();
            let n = radar.aperture.positions.len().max(1) as f64;
            let centre = radar
                .aperture
                .positions
                .iter()
                .fold(Vector3::zeros(), |a, p| a + p.coords)
                / n;
            imaged.push(Imaged {
                stats: ScanStats {
                    station: c.station,
                    capture: rel.clone(),
                    grid_dims: grid.dims,
                    voxel_m: grid.voxel,
                    imaged_voxels: near.len(),
                    image_seconds,
                    radar_points: 0,
                    map_points_reached: 0,
                },
                name: key.trim_start_matches("radar_").to_string(),
                stamp_ns: c.stamp_ns,
                grid,
                t_map_radar,
                power,
                centre: t_map_radar * Point3::from(centre),
            });
        }
    }
    if imaged.is_empty() {
        return Ok(RadarLayer {
            stats: RadarStats {
                mips,
                warnings,
                ..RadarStats::default()
            },
            samples: Vec::new(),
            returns: Vec::new(),
        });
    }
    let strongest = imaged
        .iter()
        .flat_map(|s| s.power.iter())
        .fold(0.0f32, |a, &b| a.max(b));
    if !(strongest.is_finite() && strongest > 0.0) {
        return Err(PipelineError::Invalid(format!(
            "{}: the radar scans image to nothing (strongest return {strongest})",
            root.display()
        )));
    }
    let floor = strongest * 10f32.powf(-(cfg.dynamic_range_db as f32) / 10.0);
    let (positions, normals) = (points.positions(), points.normals());
    let mut intensity = points.intensity().to_vec();
    let mut incidence = points.incidence().to_vec();
    let mut samples = Vec::new();
    let mut returns = Vec::new();
    let mut stats = RadarStats {
        mips,
        warnings,
        ..RadarStats::default()
    };
    for scan in &mut imaged {
        let grid = &scan.grid;
        let keep: Vec<usize> = (0..scan.power.len())
            .into_par_iter()
            .filter(|&i| scan.power[i] >= floor && in_beam(&grid.centre_at(i), cfg))
            .collect();
        let t_radar_map = scan.t_map_radar.inverse();
        let kept: Vec<[f32; 3]> = keep
            .par_iter()
            .map(|&i| voxel_position(&scan.grid, &scan.t_map_radar, i))
            .collect();
        let tree = Neighbours::new(&kept, &scan.stats.capture)?;
        let radius = cfg.attach_radius_m as f32;
        let found: Vec<Option<(f64, f64)>> = positions
            .par_iter()
            .enumerate()
            .map(|(i, p)| {
                let at = Point3::from(p.map(f64::from));
                if !in_beam(&(t_radar_map * at), cfg) {
                    return None;
                }
                let best = tree
                    .within(p, radius)
                    .iter()
                    .map(|&(j, _)| scan.power[keep[j]])
                    .fold(f32::NAN, f32::max);
                if best.is_nan() {
                    return None;
                }
                let los = (scan.centre - at).try_normalize(1e-9)?;
                let n = normals.map_or(los, |n| Vector3::from(n[i].map(f64::from)));
                let angle = n.dot(&los).abs().clamp(0.0, 1.0).acos();
                Some((f64::from(best), angle))
            })
            .collect();
        scan.stats.radar_points = kept.len();
        returns.push(RadarReturns {
            name: std::mem::take(&mut scan.name),
            stamp_ns: scan.stamp_ns,
            positions: kept,
            power_db: keep.iter().map(|&i| 10.0 * scan.power[i].log10()).collect(),
        });
        for (i, f) in found.iter().enumerate() {
            let Some((value, angle)) = *f else { continue };
            scan.stats.map_points_reached += 1;
            samples.push(Sample {
                point: i,
                incidence: angle,
                intensity: value,
            });
            if intensity[i].is_nan() || value as f32 > intensity[i] {
                intensity[i] = value as f32;
                incidence[i] = angle as f32;
            }
        }
        stats.scans.push(scan.stats.clone());
    }
    stats.points_with_return = intensity.iter().filter(|v| !v.is_nan()).count();
    points.intensity_mut().copy_from_slice(&intensity);
    points.incidence_mut().copy_from_slice(&incidence);
    Ok(RadarLayer {
        stats,
        samples,
        returns,
    })
}
