//! Radar detection frames from CSV, one file a frame: `# stamp_ns N` and `# frame_id F`
//! comment lines, a header, one detection a row. Columns are found by name, in polar form
//! (`range_m`, `azimuth_rad`, optional `elevation_rad`, `radial_velocity_mps`, optional
//! `intensity`) or Cartesian (`x_m`, `y_m`, optional `z_m`, `radial_velocity_mps`, optional
//! `intensity`); other columns are ignored, and a header with neither form is an error naming
//! what it lacks.

use fusemap_core::radar::RadarScan;
use fusemap_core::{CoreError, Result};
use nalgebra::{Point3, Vector3};
use std::path::Path;

/// One detection in the radar frame (x forward, y left, z up).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Detection {
    pub position: Point3<f64>,
    /// Range rate, m/s (positive moving away).
    pub radial_velocity: f64,
    pub intensity: f64,
}

impl Detection {
    /// The unit line of sight from the radar to the detection.
    pub fn direction(&self) -> Vector3<f64> {
        self.position.coords.normalize()
    }
}

/// One frame of detections.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    pub stamp_ns: u64,
    pub detections: Vec<Detection>,
}

/// Reads one frame file; `what` names it in errors.
pub fn read_frame(path: &Path) -> Result<Frame> {
    let what = path.display().to_string();
    let text = std::fs::read_to_string(path)
        .map_err(|e| CoreError::invalid(&what, format!("cannot read: {e}")))?;
    let mut stamp_ns = None;
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let mut header = None;
    for (n, l) in lines.by_ref() {
        if let Some(c) = l.strip_prefix('#') {
            if let Some(v) = c.trim().strip_prefix("stamp_ns") {
                stamp_ns = Some(v.trim().parse::<u64>().map_err(|_| {
                    CoreError::invalid(
                        &what,
                        format!("line {}: bad stamp_ns '{}'", n + 1, v.trim()),
                    )
                })?);
            }
            continue;
        }
        header = Some(l);
        break;
    }
    let header = header.ok_or_else(|| CoreError::invalid(&what, "no header line"))?;
    let stamp_ns = stamp_ns.ok_or_else(|| CoreError::invalid(&what, "no '# stamp_ns' line"))?;
    let cols: Vec<&str> = header.split(',').map(str::trim).collect();
    let col = |name: &str| cols.iter().position(|c| *c == name);
    let velocity = col("radial_velocity_mps")
        .ok_or_else(|| CoreError::invalid(&what, "no radial_velocity_mps column"))?;
    let intensity = col("intensity");
    enum Form {
        Polar(usize, usize, Option<usize>),
        Cartesian(usize, usize, Option<usize>),
    }
    let form = match (col("range_m"), col("azimuth_rad"), col("x_m"), col("y_m")) {
        (Some(r), Some(a), _, _) => Form::Polar(r, a, col("elevation_rad")),
        (_, _, Some(x), Some(y)) => Form::Cartesian(x, y, col("z_m")),
        _ => {
            return Err(CoreError::invalid(
                &what,
                format!(
                    "header '{header}' has neither range_m and azimuth_rad nor x_m and y_m columns"
                ),
            ));
        }
    };
    let mut detections = Vec::new();
    for (n, l) in lines {
        if l.starts_with('#') {
            continue;
        }
        let v: Vec<f64> = l
            .split(',')
            .map(|f| f.trim().parse::<f64>())
            .collect::<std::result::Result<_, _>>()
            .ok()
            .filter(|v: &Vec<f64>| v.len() == cols.len() && v.iter().all(|x| x.is_finite()))
            .ok_or_else(|| {
                CoreError::invalid(
                    &what,
                    format!("line {}: expected {} finite numbers", n + 1, cols.len()),
                )
            })?;
        let position = match form {
            Form::Polar(r, a, e) => {
                let el = e.map_or(0.0, |e| v[e]);
                Point3::new(
                    v[r] * el.cos() * v[a].cos(),
                    v[r] * el.cos() * v[a].sin(),
                    v[r] * el.sin(),
                )
            }
            Form::Cartesian(x, y, z) => Point3::new(v[x], v[y], z.map_or(0.0, |z| v[z])),
        };
        detections.push(Detection {
            position,
            radial_velocity: v[velocity],
            intensity: intensity.map_or(0.0, |i| v[i]),
        });
    }
    Ok(Frame {
        stamp_ns,
        detections,
    })
}

/// Reads frame files in order; fails when a stamp does not follow the one before.
pub fn read_frames(paths: &[impl AsRef<Path>]) -> Result<Vec<Frame>> {
    let frames = paths
        .iter()
        .map(|p| read_frame(p.as_ref()))
        .collect::<Result<Vec<_>>>()?;
    in_time_order(frames, |k| paths[k].as_ref().display().to_string())
}

/// The frames of a detection sequence (e.g. an MCAP of `foxglove.PointCloud` messages read by
/// `fusemap_io::radar_scans`), in order; fails when a stamp does not follow the one before.
pub fn frames_of_scans(scans: &[RadarScan]) -> Result<Vec<Frame>> {
    let frames = scans
        .iter()
        .map(|s| Frame {
            stamp_ns: s.stamp_ns,
            detections: s
                .detections
                .iter()
                .map(|d| Detection {
                    position: d.position(),
                    radial_velocity: d.radial_velocity,
                    intensity: d.intensity,
                })
                .collect(),
        })
        .collect();
    in_time_order(frames, |k| format!("message {k}"))
}

/// `frames` if every stamp follows the one before; `name(k)` names frame `k` in the error.
fn in_time_order(frames: Vec<Frame>, name: impl Fn(usize) -> String) -> Result<Vec<Frame>> {
    for (k, w) in frames.windows(2).enumerate() {
        if w[0].stamp_ns >= w[1].stamp_ns {
            return Err(CoreError::invalid(
                name(k + 1),
                format!(
                    "stamp {} does not follow the previous frame's {}",
                    w[1].stamp_ns, w[0].stamp_ns
                ),
            ));
        }
    }
    Ok(frames)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scans_become_frames_in_time_order_or_are_refused() {
        let scan = |stamp_ns| RadarScan {
            stamp_ns,
            frame_id: "radar".into(),
            detections: vec![fusemap_core::radar::Detection {
                range: 2.0,
                azimuth: 0.5,
                elevation: 0.0,
                radial_velocity: -0.3,
                intensity: 4.0,
            }],
        };
        let f = frames_of_scans(&[scan(10), scan(20)]).unwrap();
        let p = f[1].detections[0].position;
        assert!(
            (p.x - 2.0 * 0.5f64.cos()).abs() < 1e-12 && (p.y - 2.0 * 0.5f64.sin()).abs() < 1e-12
        );
        let e = frames_of_scans(&[scan(20), scan(10)])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("message 1") && e.contains("does not follow"),
            "{e}"
        );
    }

    fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    #[test]
    fn polar_and_cartesian_frames_read_alike() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path();
        let a = write(
            dir,
            "a.csv",
            "# stamp_ns 10\nrange_m,azimuth_rad,elevation_rad,radial_velocity_mps,intensity\n2,0.5,0.1,-1,30\n",
        );
        let b = write(
            dir,
            "b.csv",
            "# stamp_ns 20\nx_m,y_m,z_m,radial_velocity_mps\n1,2,0,0.5\n",
        );
        let f = read_frames(&[&a, &b]).unwrap();
        let p = f[0].detections[0].position;
        assert!((p.coords.norm() - 2.0).abs() < 1e-12 && (p.y.atan2(p.x) - 0.5).abs() < 1e-12);
        assert_eq!(f[1].detections[0].position, Point3::new(1.0, 2.0, 0.0));
        // Out of order, unknown columns, a short row.
        assert!(
            read_frames(&[&b, &a])
                .unwrap_err()
                .to_string()
                .contains("does not follow")
        );
        let c = write(dir, "c.csv", "# stamp_ns 5\nfoo,radial_velocity_mps\n1,2\n");
        assert!(read_frame(&c).unwrap_err().to_string().contains("neither"));
        let d = write(
            dir,
            "d.csv",
            "# stamp_ns 5\nx_m,y_m,radial_velocity_mps\n1,2\n",
        );
        assert!(read_frame(&d).unwrap_err().to_string().contains("line 3"));
        let e = write(dir, "e.csv", "x_m,y_m,radial_velocity_mps\n");
        assert!(read_frame(&e).unwrap_err().to_string().contains("stamp_ns"));
    }
}
