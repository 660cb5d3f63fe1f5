//! Small CSV tables with a header (stamps files, mounts files, truth files) and planar truth
//! poses from them: a stamp column in decimal seconds of any length, `x`, `y` (metres) and
//! `yaw` (radians), as RadarScenes' `timestamp_and_odom.csv` gives them (`timestamp_odom`,
//! `x_loc`, `y_loc`, `yaw_loc`). Poses are kept in file order with repeated stamps, as evo
//! keeps a reference's; stamps must not decrease once sorted by the caller.

use crate::{PipelineError, Result};
use fusemap_core::csv_fields::csv_fields;
use fusemap_core::{Pose, TrajectorySample};
use nalgebra::{Translation3, UnitQuaternion, Vector3};
use std::borrow::Cow;
use std::path::{Path, PathBuf};

/// A CSV table: its header and its rows' fields.
pub struct Rows {
    path: PathBuf,
    header: Vec<String>,
    cells: Vec<Vec<String>>,
    /// The line of each row in the file (1-based), for errors.
    lines: Vec<usize>,
}

/// Reads `path` as a table: the first non-empty line not starting with `#` is the header;
/// every row must have the header's width.
pub fn read_truth_rows(path: &Path) -> Result<Rows> {
    let text = fusemap_io::input_file::read_text(path)?;
    let mut header: Option<Vec<String>> = None;
    let (mut cells, mut lines) = (Vec::new(), Vec::new());
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let fields: Vec<String> = csv_fields(line).into_iter().map(Cow::into_owned).collect();
        match &header {
            None => header = Some(fields),
            Some(h) if h.len() != fields.len() => {
                return Err(PipelineError::Invalid(format!(
                    "{}: line {}: {} fields where the header has {}",
                    path.display(),
                    n + 1,
                    fields.len(),
                    h.len()
                )));
            }
            Some(_) => {
                cells.push(fields);
                lines.push(n + 1);
            }
        }
    }
    let header = header
        .ok_or_else(|| PipelineError::Invalid(format!("{}: no header line", path.display())))?;
    Ok(Rows {
        path: path.into(),
        header,
        cells,
        lines,
    })
}

impl Rows {
    pub fn len(&self) -> usize {
        self.cells.len()
    }

    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }

    /// The index of the column named `name`.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    pub fn text(&self, row: usize, col: usize) -> &str {
        &self.cells[row][col]
    }

    fn bad(&self, row: usize, col: usize, what: &str) -> PipelineError {
        PipelineError::Invalid(format!(
            "{}: line {}: {} '{}' is not {what}",
            self.path.display(),
            self.lines[row],
            self.header[col],
            self.cells[row][col]
        ))
    }

    /// A finite number.
    pub fn number(&self, row: usize, col: usize) -> Result<f64> {
        self.cells[row][col]
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| self.bad(row, col, "a finite number"))
    }

    /// A stamp: decimal seconds of any length (`seconds`) or integer nanoseconds.
    pub fn stamp_ns(&self, row: usize, col: usize, seconds: bool) -> Result<u64> {
        let text = &self.cells[row][col];
        let ns = if seconds {
            fusemap_core::seconds::seconds_to_ns(text)
        } else {
            text.parse::<u64>().ok()
        };
        ns.ok_or_else(|| {
            self.bad(
                row,
                col,
                if seconds {
                    "a time in seconds"
                } else {
                    "a time in nanoseconds"
                },
            )
        })
    }

    /// Planar poses at the stamps of `at` (column, seconds?) from the `x, y, yaw` columns.
    pub fn poses(
        &self,
        at: (usize, bool),
        [x, y, yaw]: [usize; 3],
    ) -> Result<Vec<TrajectorySample>> {
        (0..self.len())
            .map(|r| {
                let t = Vector3::new(self.number(r, x)?, self.number(r, y)?, 0.0);
                let pose = Pose::from_parts(
                    Translation3::from(t),
                    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), self.number(r, yaw)?),
                );
                Ok(TrajectorySample {
                    stamp_ns: self.stamp_ns(r, at.0, at.1)?,
                    pose,
                })
            })
            .collect()
    }
}

/// The `x, y, yaw` columns of a table of planar poses (`x_loc`, `y_loc`, `yaw_loc` or `x`,
/// `y`, `yaw`), if it has them.
pub fn pose_columns(rows: &Rows) -> Option<[usize; 3]> {
    let pick = |names: [&str; 2]| names.iter().find_map(|n| rows.column(n));
    Some([
        pick(["x_loc", "x"])?,
        pick(["y_loc", "y"])?,
        pick(["yaw_loc", "yaw"])?,
    ])
}

/// A CSV of planar truth poses: a stamp column (`timestamp_odom`, `timestamp`, `stamp`,
/// `time` or `t`, seconds) and `x, y, yaw` columns; sorted by stamp (stably, repeats kept).
pub fn read_truth_csv(path: &Path) -> Result<Vec<TrajectorySample>> {
    let rows = read_truth_rows(path)?;
    let at = ["timestamp_odom", "timestamp", "stamp", "time", "t"]
        .iter()
        .find_map(|n| rows.column(n));
    let (Some(at), Some(cols)) = (at, pose_columns(&rows)) else {
        return Err(PipelineError::Invalid(format!(
            "{}: a truth CSV needs a stamp column (timestamp_odom, timestamp, stamp, time or t, \
             seconds) and x, y, yaw (or x_loc, y_loc, yaw_loc) columns",
            path.display()
        )));
    };
    let mut poses = rows.poses((at, true), cols)?;
    poses.sort_by_key(|s| s.stamp_ns);
    Ok(poses)
}
