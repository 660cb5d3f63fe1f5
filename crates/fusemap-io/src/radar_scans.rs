//! Radar detection sequences: one CSV per frame, or one MCAP with a `foxglove.PointCloud`
//! message per frame (fields `x y z velocity intensity`, f32, in the radar frame).

use crate::atomic::{os_err, write_atomic};
use crate::mcap_file::out::{Out, stamp};
use crate::{IoError, Result};
use foxglove::Decode;
use foxglove::schemas::{PackedElementField, PointCloud};
use fusemap_core::radar::{Detection, RadarScan};
use std::io::Write;
use std::path::Path;

/// Topic of the detections in MCAP files.
pub const TOPIC: &str = "/radar/points";
const HEADER: &str = "range_m,azimuth_rad,elevation_rad,radial_velocity_mps,intensity";

/// Writes one frame as CSV: `# stamp_ns N` and `# frame_id F` lines, a header, a row per
/// detection.
pub fn write_scan_csv(path: &Path, scan: &RadarScan) -> Result<()> {
    let mut text = format!(
        "# stamp_ns {}\n# frame_id {}\n{HEADER}\n",
        scan.stamp_ns, scan.frame_id
    );
    for d in &scan.detections {
        text += &format!(
            "{:.6},{:.6},{:.6},{:.6},{:.6e}\n",
            d.range, d.azimuth, d.elevation, d.radial_velocity, d.intensity
        );
    }
    write_atomic(path, |w| w.write_all(text.as_bytes()).map_err(os_err(path)))
}

/// Reads a frame written by [`write_scan_csv`] (or any CSV with that header).
pub fn read_scan_csv(path: &Path) -> Result<RadarScan> {
    let text = std::fs::read_to_string(path).map_err(|e| IoError::os(path, e))?;
    let mut scan = RadarScan {
        stamp_ns: 0,
        frame_id: "radar".into(),
        detections: Vec::new(),
    };
    let mut header = false;
    for (n, line) in text.lines().enumerate() {
        let bad = |p: String| IoError::format(path, format!("line {}: {p}", n + 1));
        if let Some(c) = line.strip_prefix('#') {
            match c.split_whitespace().collect::<Vec<_>>()[..] {
                ["stamp_ns", v] => {
                    scan.stamp_ns = v.parse().map_err(|_| bad(format!("bad stamp '{v}'")))?
                }
                ["frame_id", v] => scan.frame_id = v.to_owned(),
                _ => {}
            }
            continue;
        }
        if !header {
            if line.trim() != HEADER {
                return Err(bad(format!("expected the header '{HEADER}'")));
            }
            header = true;
            continue;
        }
        let v: Vec<f64> = line
            .split(',')
            .map(|x| x.trim().parse::<f64>())
            .collect::<std::result::Result<_, _>>()
            .map_err(|_| bad("not five numbers".into()))?;
        let [range, azimuth, elevation, radial_velocity, intensity] = v[..] else {
            return Err(bad(format!("{} values, expected 5", v.len())));
        };
        if v.iter().any(|x| !x.is_finite()) || range < 0.0 {
            return Err(bad("values must be finite and the range >= 0".into()));
        }
        scan.detections.push(Detection {
            range,
            azimuth,
            elevation,
            radial_velocity,
            intensity,
        });
    }
    if !header {
        return Err(IoError::format(path, format!("no '{HEADER}' header")));
    }
    Ok(scan)
}

/// Writes a sequence of frames as MCAP (zstd chunks), one point cloud per frame.
pub fn write_scans_mcap(path: &Path, scans: &[RadarScan]) -> Result<()> {
    write_atomic(path, |file| {
        let mut out = Out::create(file, path)?;
        let ch = out.channel::<PointCloud>(TOPIC)?;
        let fields = ["x", "y", "z", "velocity", "intensity"]
            .iter()
            .enumerate()
            .map(|(k, n)| PackedElementField {
                name: (*n).into(),
                offset: 4 * k as u32,
                r#type: 7,
            })
            .collect::<Vec<_>>();
        for s in scans {
            let mut data = Vec::with_capacity(s.detections.len() * 20);
            for d in &s.detections {
                let p = d.position();
                for v in [p.x, p.y, p.z, d.radial_velocity, d.intensity] {
                    data.extend_from_slice(&(v as f32).to_le_bytes());
                }
            }
            let msg = PointCloud {
                timestamp: Some(stamp(path, s.stamp_ns)?),
                frame_id: s.frame_id.clone(),
                pose: None,
                point_stride: 20,
                fields: fields.clone(),
                data: data.into(),
            };
            out.encoded(ch, s.stamp_ns, &msg)?;
        }
        out.w.finish().map_err(out.err())?;
        Ok(())
    })
}

/// Where a point cloud message keeps each detection value: byte offset and
/// `foxglove.NumericType` of `x`, `y`, optional `z`, the radial velocity and an optional
/// intensity.
struct FieldLayout {
    x: (usize, u8),
    y: (usize, u8),
    z: Option<(usize, u8)>,
    velocity: (usize, u8),
    intensity: Option<(usize, u8)>,
}

impl FieldLayout {
    /// The layout the message's fields declare: `x`, `y` (and `z`) by name, the radial
    /// velocity as `velocity`, `radial_velocity`, `doppler` or `v_r`, the intensity as
    /// `intensity`, `rcs`, `power` or `snr`; every field inside the stride.
    fn of(fields: &[PackedElementField], stride: usize) -> std::result::Result<Self, String> {
        let find = |names: &[&str]| -> std::result::Result<Option<(usize, u8)>, String> {
            let Some(f) = fields.iter().find(|f| names.contains(&f.name.as_str())) else {
                return Ok(None);
            };
            let ty = u8::try_from(f.r#type).unwrap_or(0);
            let size = match ty {
                1 | 2 => 1,
                3 | 4 => 2,
                5..=7 => 4,
                8 => 8,
                _ => {
                    return Err(format!(
                        "field {} has unknown numeric type {}",
                        f.name, f.r#type
                    ));
                }
            };
            if f.offset as usize + size > stride {
                return Err(format!(
                    "field {} lies outside the {stride}-byte point",
                    f.name
                ));
            }
            Ok(Some((f.offset as usize, ty)))
        };
        let need =
            |names: &[&str]| find(names)?.ok_or_else(|| format!("no {} field", names.join(" / ")));
        Ok(FieldLayout {
            x: need(&["x"])?,
            y: need(&["y"])?,
            z: find(&["z"])?,
            velocity: need(&["velocity", "radial_velocity", "doppler", "v_r"])?,
            intensity: find(&["intensity", "rcs", "power", "snr"])?,
        })
    }
}

/// The little-endian number of `foxglove.NumericType` `ty` (checked by `FieldLayout::of`) at
/// `b[at..]`.
fn read_number(b: &[u8], at: usize, ty: u8) -> f64 {
    let four = || [b[at], b[at + 1], b[at + 2], b[at + 3]];
    match ty {
        1 => f64::from(b[at]),
        2 => f64::from(b[at] as i8),
        3 => f64::from(u16::from_le_bytes([b[at], b[at + 1]])),
        4 => f64::from(i16::from_le_bytes([b[at], b[at + 1]])),
        5 => f64::from(u32::from_le_bytes(four())),
        6 => f64::from(i32::from_le_bytes(four())),
        7 => f64::from(f32::from_le_bytes(four())),
        _ => f64::from_le_bytes(std::array::from_fn(|k| b[at + k])),
    }
}

/// Reads the detection frames of an MCAP: every `foxglove.PointCloud` message on
/// `/radar/points` ([`write_scans_mcap`] writes them), its fields found by name whatever their
/// order and numeric type (`x`, `y`, `z`; `velocity`, `radial_velocity`, `doppler` or `v_r`;
/// `intensity`, `rcs`, `power` or `snr`); positions are turned back into range, azimuth and
/// elevation.
pub fn read_scans_mcap(path: &Path) -> Result<Vec<RadarScan>> {
    let data = std::fs::read(path).map_err(|e| IoError::os(path, e))?;
    if !data.starts_with(mcap::MAGIC) {
        return Err(IoError::at(path, 0, "not an MCAP file (bad magic)"));
    }
    let mut scans = Vec::new();
    crate::mcap_file::records::for_each_message(&data, path, |topic, seq, payload| {
        if topic != TOPIC {
            return Ok(());
        }
        let bad = |p: String| IoError::format(path, format!("{topic} message {seq}: {p}"));
        let msg = PointCloud::decode(payload).map_err(|e| bad(e.to_string()))?;
        let stride = msg.point_stride as usize;
        let layout = FieldLayout::of(&msg.fields, stride).map_err(bad)?;
        if stride == 0 || !msg.data.len().is_multiple_of(stride) {
            return Err(bad(format!(
                "{} bytes are not a whole number of {stride}-byte points",
                msg.data.len()
            )));
        }
        let t = msg.timestamp.map_or(0, |t| {
            u64::from(t.sec()) * 1_000_000_000 + u64::from(t.nsec())
        });
        let detections: Vec<Detection> = msg
            .data
            .chunks_exact(stride)
            .map(|b| {
                let get = |f: Option<(usize, u8)>| f.map_or(0.0, |(at, ty)| read_number(b, at, ty));
                let (x, y, z) = (get(Some(layout.x)), get(Some(layout.y)), get(layout.z));
                let range = (x * x + y * y + z * z).sqrt();
                Detection {
                    range,
                    azimuth: y.atan2(x),
                    elevation: if range > 0.0 { (z / range).asin() } else { 0.0 },
                    radial_velocity: get(Some(layout.velocity)),
                    intensity: get(layout.intensity),
                }
            })
            .collect();
        if detections.iter().any(|d| {
            ![d.range, d.radial_velocity, d.intensity]
                .iter()
                .all(|v| v.is_finite())
        }) {
            return Err(bad("a detection holds a non-finite value".into()));
        }
        scans.push(RadarScan {
            stamp_ns: t,
            frame_id: msg.frame_id,
            detections,
        });
        Ok(())
    })?;
    Ok(scans)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scan(t: u64) -> RadarScan {
        RadarScan {
            stamp_ns: t,
            frame_id: "radar".into(),
            detections: vec![
                Detection {
                    range: 3.25,
                    azimuth: 0.3,
                    elevation: -0.05,
                    radial_velocity: -0.8,
                    intensity: 12.5,
                },
                Detection {
                    range: 7.0,
                    azimuth: -0.6,
                    elevation: 0.1,
                    radial_velocity: 0.1,
                    intensity: 0.5,
                },
            ],
        }
    }

    #[test]
    fn csv_and_mcap_round_trips() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("frame.csv");
        write_scan_csv(&f, &scan(42)).unwrap();
        let back = read_scan_csv(&f).unwrap();
        assert_eq!(back.stamp_ns, 42);
        assert!((back.detections[0].azimuth - 0.3).abs() < 1e-6);
        let m = dir.path().join("scans.mcap");
        write_scans_mcap(&m, &[scan(1), scan(2_000_000_000)]).unwrap();
        let back = read_scans_mcap(&m).unwrap();
        assert_eq!(back.len(), 2);
        assert_eq!(back[1].stamp_ns, 2_000_000_000);
        let d = back[0].detections[1];
        assert!(
            (d.range - 7.0).abs() < 1e-5
                && (d.azimuth + 0.6).abs() < 1e-5
                && (d.elevation - 0.1).abs() < 1e-5
        );
        // Another tool's layout: float64 coordinates, `doppler` first, no intensity.
        let other = dir.path().join("other.mcap");
        write_atomic(&other, |file| {
            let mut out = Out::create(file, &other)?;
            let ch = out.channel::<PointCloud>(TOPIC)?;
            let field = |name: &str, offset: u32, ty: i32| PackedElementField {
                name: name.into(),
                offset,
                r#type: ty,
            };
            let mut data = (-0.25f32).to_le_bytes().to_vec();
            for v in [1.0f64, 2.0, -0.5] {
                data.extend_from_slice(&v.to_le_bytes());
            }
            let msg = PointCloud {
                timestamp: Some(stamp(&other, 5)?),
                frame_id: "radar".into(),
                pose: None,
                point_stride: 28,
                fields: vec![
                    field("doppler", 0, 7),
                    field("x", 4, 8),
                    field("y", 12, 8),
                    field("z", 20, 8),
                ],
                data: data.into(),
            };
            out.encoded(ch, 5, &msg)?;
            out.w.finish().map_err(out.err())?;
            Ok(())
        })
        .unwrap();
        let d = read_scans_mcap(&other).unwrap()[0].detections[0];
        let p = d.position();
        assert!((p - nalgebra::Point3::new(1.0, 2.0, -0.5)).norm() < 1e-12);
        assert_eq!((d.radial_velocity, d.intensity), (-0.25, 0.0));
        std::fs::write(&f, "range,az\n1,2\n").unwrap();
        assert!(
            read_scan_csv(&f)
                .unwrap_err()
                .to_string()
                .contains("frame.csv")
        );
    }
}
