//! Radar detection frames from CSV, as radar drivers and loggers write them: one file a frame
//! (`# stamp_ns N` comment lines or a stamp column, a header, one detection a row) or one file
//! holding a whole recording, with a frame column or a stamp column telling its frames
//! apart. Columns are found by name through a [`Columns`] map, in polar form (range, azimuth,
//! optional elevation) or Cartesian (x, y, optional z), with the range rate and an optional
//! intensity (RCS in dBsm, negative included, or SNR). Where the map keeps fusemap's own
//! names, the names drivers and public datasets use are found too ([`ALIASES`]: RadarScenes'
//! `range, azimuth, vr, rcs`, say). Columns derived from a dataset's truth (RadarScenes'
//! `vr_comp`, `x_cc`, `x_seq`, `label_id`, ...) are never read: naming one is an error.
//! Other columns are ignored; a header lacking what the map names is an error naming the
//! missing columns, and every bad row is named by file and line.

use crate::frames::{Detection, Frame, in_time_order};
use fusemap_core::csv_fields::csv_fields;
use fusemap_core::{CoreError, Result};
use nalgebra::Point3;
use std::path::Path;

/// Other names each quantity goes by, tried where the map keeps fusemap's own name.
pub const ALIASES: [(&str, &[&str]); 8] = [
    ("range", &["range", "r"]),
    ("azimuth", &["azimuth", "az"]),
    ("elevation", &["elevation", "el"]),
    ("x", &["x"]),
    ("y", &["y"]),
    ("z", &["z"]),
    (
        "velocity",
        &["vr", "radial_velocity", "range_rate", "doppler", "v_r"],
    ),
    ("intensity", &["rcs", "snr", "power"]),
];

/// Columns a dataset derives from its truth (ego-motion-compensated range rates, positions
/// placed by the true poses, labels): never odometry input.
pub const TRUTH_DERIVED: [&str; 9] = [
    "vr_comp",
    "x_cc",
    "y_cc",
    "x_seq",
    "y_seq",
    "label_id",
    "track_id",
    "uuid",
    "instance_id",
];

/// The names of the columns that hold each quantity, and their units.
#[derive(Debug, Clone, PartialEq)]
pub struct Columns {
    pub range: String,
    pub azimuth: String,
    pub elevation: String,
    pub x: String,
    pub y: String,
    pub z: String,
    pub radial_velocity: String,
    pub intensity: String,
    /// The column numbering frames in a file that holds several.
    pub frame: String,
    /// The column of frame stamps.
    pub stamp: String,
    /// Angles in degrees rather than radians.
    pub degrees: bool,
    /// Stamps in seconds (decimal) rather than integer nanoseconds.
    pub stamp_seconds: bool,
}

impl Default for Columns {
    /// fusemap's own names: `range_m`, `azimuth_rad`, `elevation_rad`, `x_m`, `y_m`, `z_m`,
    /// `radial_velocity_mps`, `intensity`, `frame`, `stamp_ns`.
    fn default() -> Self {
        Columns {
            range: "range_m".into(),
            azimuth: "azimuth_rad".into(),
            elevation: "elevation_rad".into(),
            x: "x_m".into(),
            y: "y_m".into(),
            z: "z_m".into(),
            radial_velocity: "radial_velocity_mps".into(),
            intensity: "intensity".into(),
            frame: "frame".into(),
            stamp: "stamp_ns".into(),
            degrees: false,
            stamp_seconds: false,
        }
    }
}

impl Columns {
    /// fusemap's names with the overrides of `spec`, comma-separated `key=column` pairs with
    /// keys `range`, `azimuth`, `elevation`, `x`, `y`, `z`, `velocity`, `intensity`, `frame`,
    /// `stamp`, and the units `angles=deg|rad` and `stamps=ns|s`; e.g.
    /// `velocity=doppler,intensity=snr,angles=deg,stamp=t,stamps=s`.
    pub fn parse(spec: &str) -> Result<Columns> {
        let mut c = Columns::default();
        for pair in spec.split(',').map(str::trim).filter(|p| !p.is_empty()) {
            let (key, value) = pair
                .split_once('=')
                .map(|(k, v)| (k.trim(), v.trim()))
                .ok_or_else(|| {
                    CoreError::invalid("columns", format!("'{pair}' is not key=column"))
                })?;
            let slot = match key {
                "range" => &mut c.range,
                "azimuth" => &mut c.azimuth,
                "elevation" => &mut c.elevation,
                "x" => &mut c.x,
                "y" => &mut c.y,
                "z" => &mut c.z,
                "velocity" => &mut c.radial_velocity,
                "intensity" => &mut c.intensity,
                "frame" => &mut c.frame,
                "stamp" => &mut c.stamp,
                "angles" | "stamps" => {
                    let (flag, yes, no) = match key {
                        "angles" => (&mut c.degrees, "deg", "rad"),
                        _ => (&mut c.stamp_seconds, "s", "ns"),
                    };
                    *flag = match value {
                        v if v == yes => true,
                        v if v == no => false,
                        v => {
                            return Err(CoreError::invalid(
                                "columns",
                                format!("{key}={v}: expected {yes} or {no}"),
                            ));
                        }
                    };
                    continue;
                }
                other => {
                    return Err(CoreError::invalid(
                        "columns",
                        format!(
                            "unknown key '{other}': expected range, azimuth, elevation, x, y, \
                             z, velocity, intensity, frame, stamp, angles or stamps"
                        ),
                    ));
                }
            };
            if TRUTH_DERIVED.contains(&value) {
                return Err(CoreError::invalid(
                    "columns",
                    format!(
                        "{key}={value}: '{value}' is derived from the dataset's truth, not radar input"
                    ),
                ));
            }
            *slot = value.to_owned();
        }
        Ok(c)
    }
}

/// Where the quantities sit in a header.
struct Layout {
    position: Position,
    velocity: usize,
    intensity: Option<usize>,
    frame: Option<usize>,
    stamp: Option<usize>,
    width: usize,
}

enum Position {
    Polar(usize, usize, Option<usize>),
    Cartesian(usize, usize, Option<usize>),
}

impl Layout {
    fn of(header: &str, c: &Columns, what: &str) -> Result<Layout> {
        let cols = csv_fields(header);
        let own = Columns::default();
        let exact = |name: &str| cols.iter().position(|h| *h == name);
        // The mapped name, or where it is fusemap's own, the first alias the header has.
        let col = |key: &str, name: &str, own: &str| {
            let aliases = ALIASES
                .iter()
                .find(|(k, _)| *k == key)
                .map_or(&[][..], |a| a.1);
            exact(name).or_else(|| {
                (name == own)
                    .then(|| aliases.iter().find_map(|n| exact(n)))
                    .flatten()
            })
        };
        let (range, azimuth) = (
            col("range", &c.range, &own.range),
            col("azimuth", &c.azimuth, &own.azimuth),
        );
        let (x, y) = (col("x", &c.x, &own.x), col("y", &c.y, &own.y));
        let position = match (range, azimuth, x, y) {
            (Some(r), Some(a), _, _) => {
                Position::Polar(r, a, col("elevation", &c.elevation, &own.elevation))
            }
            (_, _, Some(x), Some(y)) => Position::Cartesian(x, y, col("z", &c.z, &own.z)),
            _ => {
                return Err(CoreError::invalid(
                    what,
                    format!(
                        "header '{header}' has neither {} and {} nor {} and {} columns",
                        c.range, c.azimuth, c.x, c.y
                    ),
                ));
            }
        };
        let velocity =
            col("velocity", &c.radial_velocity, &own.radial_velocity).ok_or_else(|| {
                CoreError::invalid(
                    what,
                    format!("header '{header}' has no {} column", c.radial_velocity),
                )
            })?;
        Ok(Layout {
            position,
            velocity,
            intensity: col("intensity", &c.intensity, &own.intensity),
            frame: exact(&c.frame),
            stamp: exact(&c.stamp),
            width: cols.len(),
        })
    }
}

/// One parsed row: its detection, frame number and stamp (when the file has those columns).
struct Row {
    detection: Detection,
    frame: Option<String>,
    stamp_ns: Option<u64>,
}

/// The comment stamp (`# stamp_ns N`), layout and rows of a CSV file.
fn read_rows(path: &Path, c: &Columns) -> Result<(Option<u64>, Layout, Vec<Row>)> {
    let what = path.display().to_string();
    let text =
        fusemap_core::regular_file::read_text(path).map_err(|e| CoreError::invalid(&what, e))?;
    let mut comment_stamp = None;
    let mut layout = None;
    let mut rows = Vec::new();
    let at = |n: usize, why: String| CoreError::invalid(&what, format!("line {}: {why}", n + 1));
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        if let Some(comment) = line.strip_prefix('#') {
            if let Some(v) = comment.trim().strip_prefix("stamp_ns") {
                let v = v.trim();
                comment_stamp = Some(
                    v.parse::<u64>()
                        .map_err(|_| at(n, format!("bad stamp_ns '{v}'")))?,
                );
            }
            continue;
        }
        let Some(l) = &layout else {
            layout = Some(Layout::of(line, c, &what)?);
            continue;
        };
        let fields = csv_fields(line);
        if fields.len() != l.width {
            return Err(at(
                n,
                format!("{} fields where the header has {}", fields.len(), l.width),
            ));
        }
        let num = |i: usize| {
            fields[i]
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| at(n, format!("'{}' is not a finite number", fields[i])))
        };
        let angle = |i: usize| num(i).map(|v| if c.degrees { v.to_radians() } else { v });
        let position = match l.position {
            Position::Polar(r, a, e) => {
                let (r, az, el) = (num(r)?, angle(a)?, e.map_or(Ok(0.0), angle)?);
                Point3::new(
                    r * el.cos() * az.cos(),
                    r * el.cos() * az.sin(),
                    r * el.sin(),
                )
            }
            Position::Cartesian(x, y, z) => Point3::new(num(x)?, num(y)?, z.map_or(Ok(0.0), num)?),
        };
        let stamp_ns = l
            .stamp
            .map(|i| {
                parse_stamp(&fields[i], c.stamp_seconds)
                    .ok_or_else(|| at(n, format!("bad stamp '{}'", fields[i])))
            })
            .transpose()?;
        rows.push(Row {
            detection: Detection::new(
                position,
                num(l.velocity)?,
                l.intensity.map_or(Ok(0.0), num)?,
            ),
            frame: l.frame.map(|i| fields[i].to_string()),
            stamp_ns,
        });
    }
    let layout = layout.ok_or_else(|| CoreError::invalid(&what, "no header line"))?;
    Ok((comment_stamp, layout, rows))
}

/// A stamp in integer nanoseconds, or decimal seconds of any length when `seconds` (rounded
/// at the nanosecond, [`fusemap_core::seconds`]).
fn parse_stamp(text: &str, seconds: bool) -> Option<u64> {
    if seconds {
        fusemap_core::seconds::seconds_to_ns(text)
    } else {
        text.parse::<u64>().ok()
    }
}

/// Reads a file of one frame, stamped by a `# stamp_ns` line or its stamp column.
pub fn read_frame(path: &Path, c: &Columns) -> Result<Frame> {
    let what = path.display().to_string();
    let (comment, _, rows) = read_rows(path, c)?;
    let stamps: Vec<u64> = rows.iter().filter_map(|r| r.stamp_ns).collect();
    let stamp_ns = match (comment, stamps.first()) {
        (Some(s), _) => s,
        (None, Some(&s)) if stamps.iter().all(|&t| t == s) => s,
        (None, Some(_)) => {
            return Err(CoreError::invalid(
                &what,
                format!(
                    "rows carry several {} stamps: read it as a recording of frames",
                    c.stamp
                ),
            ));
        }
        (None, None) => {
            return Err(CoreError::invalid(
                &what,
                format!("no '# stamp_ns' line and no {} column", c.stamp),
            ));
        }
    };
    Ok(Frame {
        stamp_ns,
        detections: rows.into_iter().map(|r| r.detection).collect(),
    })
}

/// Reads a file of one frame stamped `stamp_ns` from elsewhere (a stamps file beside it);
/// stamps in the file itself are ignored.
pub fn read_frame_at(path: &Path, c: &Columns, stamp_ns: u64) -> Result<Frame> {
    let (_, _, rows) = read_rows(path, c)?;
    Ok(Frame {
        stamp_ns,
        detections: rows.into_iter().map(|r| r.detection).collect(),
    })
}

/// Reads frame files in order; fails when a stamp does not follow the one before.
pub fn read_frames(paths: &[impl AsRef<Path>], c: &Columns) -> Result<Vec<Frame>> {
    let frames = paths
        .iter()
        .map(|p| read_frame(p.as_ref(), c))
        .collect::<Result<Vec<_>>>()?;
    in_time_order(frames, |k| paths[k].as_ref().display().to_string())
}

/// Reads a recording of several frames from one file: consecutive rows with the same frame
/// number (or, without a frame column, the same stamp) make a frame, stamped by the stamp
/// column. Fails when frames are out of time order or a frame's rows disagree on its stamp.
pub fn read_recording(path: &Path, c: &Columns) -> Result<Vec<Frame>> {
    let what = path.display().to_string();
    let (_, layout, rows) = read_rows(path, c)?;
    if layout.stamp.is_none() {
        return Err(CoreError::invalid(
            &what,
            format!("a recording needs a {} column", c.stamp),
        ));
    }
    let mut frames: Vec<(Option<String>, Frame)> = Vec::new();
    for r in rows {
        let stamp_ns = r.stamp_ns.unwrap_or_default();
        let same = frames.last().is_some_and(|(id, f)| match (&r.frame, id) {
            (Some(a), Some(b)) => a == b,
            _ => f.stamp_ns == stamp_ns,
        });
        match frames.last_mut() {
            Some((id, f)) if same => {
                if f.stamp_ns != stamp_ns {
                    return Err(CoreError::invalid(
                        &what,
                        format!(
                            "frame {}: rows stamped {} and {stamp_ns}",
                            id.clone().unwrap_or_default(),
                            f.stamp_ns
                        ),
                    ));
                }
                f.detections.push(r.detection);
            }
            _ => frames.push((
                r.frame,
                Frame {
                    stamp_ns,
                    detections: vec![r.detection],
                },
            )),
        }
    }
    let ids: Vec<Option<String>> = frames.iter().map(|(id, _)| id.clone()).collect();
    in_time_order(frames.into_iter().map(|(_, f)| f).collect(), |k| {
        format!(
            "{what}: frame {}",
            ids[k].clone().unwrap_or_else(|| k.to_string())
        )
    })
}
