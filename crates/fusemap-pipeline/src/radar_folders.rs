//! Radar recordings laid out as automotive datasets ship them (RadarScenes' CSV export, say):
//! a directory holding one folder a radar (`radar1/`, `radar2/`, ...), each with one CSV a
//! scan named by its index (`1.csv`, `2.csv`, ... in numeric order, not name order) and a
//! stamps file beside them (`timestamp_and_odom.csv`: row K stamps scan K, in seconds of any
//! length). Where the stamps file also carries the vehicle's pose (`x_loc, y_loc, yaw_loc`
//! at `timestamp_odom`), those poses are the truth, gathered from every radar's file in time
//! order with repeated stamps kept (as evo keeps them).
//!
//! The mounts come from a CSV (`radar,x,y,yaw` with yaw in radians, or `yaw_deg`; optional
//! `z`): `--mounts FILE`, or `mounts.csv` in the directory.

use crate::truth_csv::{pose_columns, read_truth_rows};
use crate::{PipelineError, Result};
use fusemap_core::{Pose, TrajectorySample};
use fusemap_radar_odometry::frames::Frame;
use fusemap_radar_odometry::frames_csv::{Columns, read_frame_at};
use fusemap_radar_odometry::platform::MountedRadar;
use nalgebra::{Translation3, UnitQuaternion, Vector3};
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Stamp columns of a stamps file, most specific first (seconds).
const STAMP_COLUMNS: [&str; 6] = [
    "timestamp_rad",
    "timestamp_radar",
    "timestamp",
    "stamp",
    "time",
    "t",
];

/// The CSV files of `dir` named by an index, in numeric order, with their indices.
fn numbered_csvs(dir: &Path) -> Result<Vec<(u64, PathBuf)>> {
    let entries = std::fs::read_dir(dir).map_err(|error| PipelineError::Os {
        path: dir.into(),
        error,
    })?;
    let mut files: Vec<(u64, PathBuf)> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "csv"))
        .filter_map(|p| {
            let n = p.file_stem()?.to_str()?.parse::<u64>().ok()?;
            Some((n, p))
        })
        .collect();
    files.sort();
    Ok(files)
}

/// The radar folders of `dir`: its subdirectories that hold index-named CSV scans, in
/// natural order (`radar2` before `radar10`). Empty when it has none.
pub fn radar_folders(dir: &Path) -> Result<Vec<PathBuf>> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(Vec::new());
    };
    let mut dirs: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_dir())
        .filter(|p| numbered_csvs(p).is_ok_and(|f| !f.is_empty()))
        .collect();
    dirs.sort_by_key(|p| natural_key(&p.file_name().unwrap_or_default().to_string_lossy()));
    Ok(dirs)
}

/// A name split into text and numbers, so that `radar2` sorts before `radar10`.
pub fn natural_key(name: &str) -> Vec<(String, u64)> {
    let mut out = Vec::new();
    let mut text = String::new();
    let mut chars = name.chars().peekable();
    while let Some(c) = chars.next() {
        if c.is_ascii_digit() {
            let mut n = c.to_digit(10).map_or(0, u64::from);
            while let Some(d) = chars.peek().and_then(|d| d.to_digit(10)) {
                n = n.saturating_mul(10).saturating_add(u64::from(d));
                chars.next();
            }
            out.push((std::mem::take(&mut text), n));
        } else {
            text.push(c);
        }
    }
    out.push((text, 0));
    out
}

/// The stamps file of a radar folder: its CSV that is not an index-named scan (the one
/// whose name says `timestamp` when there are several).
fn stamps_file(dir: &Path) -> Result<PathBuf> {
    let entries = std::fs::read_dir(dir).map_err(|error| PipelineError::Os {
        path: dir.into(),
        error,
    })?;
    let mut others: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "csv"))
        .filter(|p| {
            p.file_stem()
                .and_then(|s| s.to_str())
                .is_none_or(|s| s.parse::<u64>().is_err())
        })
        .collect();
    others.sort();
    let named = others
        .iter()
        .position(|p| p.to_string_lossy().contains("timestamp"));
    match (named, others.len()) {
        (Some(i), _) => Ok(others.swap_remove(i)),
        (None, 1) => Ok(others.swap_remove(0)),
        (None, 0) => Err(PipelineError::Invalid(format!(
            "{}: index-named scans but no stamps file beside them (timestamp_and_odom.csv: \
             row K stamps scan K)",
            dir.display()
        ))),
        (None, _) => Err(PipelineError::Invalid(format!(
            "{}: several CSV files could be the stamps file ({}); name it timestamp*.csv",
            dir.display(),
            others
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ))),
    }
}

/// One radar folder's scans (stamped by its stamps file) and the truth poses the stamps
/// file carries (empty when it has none).
pub fn read_radar_folder(
    dir: &Path,
    columns: &Columns,
) -> Result<(Vec<Frame>, Vec<TrajectorySample>)> {
    let files = numbered_csvs(dir)?;
    let stamps_path = stamps_file(dir)?;
    let own = columns.stamp != Columns::default().stamp;
    let stamp_names: Vec<(&str, bool)> = if own {
        vec![(columns.stamp.as_str(), columns.stamp_seconds)]
    } else {
        STAMP_COLUMNS.iter().map(|c| (*c, true)).collect()
    };
    let rows = read_truth_rows(&stamps_path)?;
    let stamp_col = stamp_names
        .iter()
        .find_map(|(name, seconds)| rows.column(name).map(|i| (i, *seconds)))
        .ok_or_else(|| {
            PipelineError::Invalid(format!(
                "{}: no stamp column (looked for {})",
                stamps_path.display(),
                stamp_names
                    .iter()
                    .map(|c| c.0)
                    .collect::<Vec<_>>()
                    .join(", ")
            ))
        })?;
    let stamps: Vec<u64> = (0..rows.len())
        .map(|r| rows.stamp_ns(r, stamp_col.0, stamp_col.1))
        .collect::<Result<_>>()?;
    let base = files.first().map_or(0, |f| f.0);
    let frames = files
        .par_iter()
        .map(|(n, path)| {
            let row = (n - base) as usize;
            let stamp = *stamps.get(row).ok_or_else(|| {
                PipelineError::Invalid(format!(
                    "{}: scan {n} has no row in {} ({} rows)",
                    path.display(),
                    stamps_path.display(),
                    stamps.len()
                ))
            })?;
            read_frame_at(path, columns, stamp).map_err(PipelineError::from)
        })
        .collect::<Result<Vec<Frame>>>()?;
    let frames = fusemap_radar_odometry::frames::in_time_order(frames, |k| {
        files[k].1.display().to_string()
    })?;
    let truth = match pose_columns(&rows) {
        Some(cols) => {
            let at = rows
                .column("timestamp_odom")
                .map_or(stamp_col, |i| (i, true));
            rows.poses(at, cols)?
        }
        None => Vec::new(),
    };
    Ok((frames, truth))
}

/// The mounts of a CSV `radar,x,y,yaw` (yaw in radians, or a `yaw_deg` column; optional `z`),
/// by radar name.
pub fn read_mounts(path: &Path) -> Result<BTreeMap<String, Pose>> {
    let rows = read_truth_rows(path)?;
    let name = rows
        .column("radar")
        .or_else(|| rows.column("name"))
        .or_else(|| rows.column("sensor"));
    let (Some(name), Some(x), Some(y)) = (name, rows.column("x"), rows.column("y")) else {
        return Err(PipelineError::Invalid(format!(
            "{}: a mounts file needs radar, x, y and yaw (radians) or yaw_deg columns",
            path.display()
        )));
    };
    let yaw = rows
        .column("yaw")
        .map(|i| (i, false))
        .or_else(|| rows.column("yaw_deg").map(|i| (i, true)))
        .ok_or_else(|| {
            PipelineError::Invalid(format!("{}: no yaw or yaw_deg column", path.display()))
        })?;
    let z = rows.column("z");
    let mut out = BTreeMap::new();
    for r in 0..rows.len() {
        let mut yaw_rad = rows.number(r, yaw.0)?;
        if yaw.1 {
            yaw_rad = yaw_rad.to_radians();
        }
        let t = Vector3::new(
            rows.number(r, x)?,
            rows.number(r, y)?,
            z.map_or(Ok(0.0), |i| rows.number(r, i))?,
        );
        let pose = Pose::from_parts(
            Translation3::from(t),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw_rad),
        );
        out.insert(rows.text(r, name).to_owned(), pose);
    }
    Ok(out)
}

/// The radars of a directory of radar folders, mounted by `mounts` (or `dir/mounts.csv`),
/// and the truth their stamps files carry, in time order.
pub fn load_radar_folders(
    dir: &Path,
    folders: &[PathBuf],
    mounts: Option<&Path>,
    columns: &Columns,
) -> Result<(Vec<MountedRadar>, Vec<TrajectorySample>)> {
    let beside = dir.join("mounts.csv");
    let mounts_path = match mounts {
        Some(p) => p.to_path_buf(),
        None if beside.is_file() => beside,
        None => {
            return Err(PipelineError::Invalid(format!(
                "{}: {} radar folders but no mounts: give --mounts FILE (CSV radar,x,y,yaw \
                 with yaw in radians) or put mounts.csv in the directory",
                dir.display(),
                folders.len()
            )));
        }
    };
    let mounts = read_mounts(&mounts_path)?;
    let mut radars = Vec::new();
    let mut truth = Vec::new();
    for folder in folders {
        let name = folder
            .file_name()
            .unwrap_or_default()
            .to_string_lossy()
            .into_owned();
        let mount = *mounts.get(&name).ok_or_else(|| {
            PipelineError::Invalid(format!(
                "{}: no mount for radar {name} (it has {})",
                mounts_path.display(),
                mounts.keys().cloned().collect::<Vec<_>>().join(", ")
            ))
        })?;
        let (frames, poses) = read_radar_folder(folder, columns)
            .map_err(|e| PipelineError::Invalid(format!("radar {name}: {e}")))?;
        truth.extend(poses);
        radars.push(MountedRadar {
            name,
            mount,
            frames,
        });
    }
    truth.sort_by_key(|s| s.stamp_ns);
    Ok((radars, truth))
}
