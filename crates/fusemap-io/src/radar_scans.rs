//! Radar detection sequences: one CSV per frame, or one MCAP with a point cloud message per
//! frame: `foxglove.PointCloud` (fusemap writes fields `x y z velocity intensity`, f32, in the
//! radar frame) or ROS 2 `sensor_msgs/msg/PointCloud2` in CDR, as ROS 2 radar drivers publish
//! and bags record them.

use crate::atomic::{os_err, write_atomic};
use crate::mcap_file::out::{Out, stamp};
use crate::{IoError, Result};
use foxglove::Decode;
use foxglove::schemas::{PackedElementField, PointCloud};
use fusemap_core::csv_fields::csv_fields;
use fusemap_core::radar::{Detection, RadarScan};
use std::collections::BTreeMap;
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
    let text = crate::input_file::read_text(path)?;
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
            if csv_fields(line) != HEADER.split(',').collect::<Vec<_>>() {
                return Err(bad(format!("expected the header '{HEADER}'")));
            }
            header = true;
            continue;
        }
        let v: Vec<f64> = csv_fields(line)
            .iter()
            .map(|x| x.parse::<f64>())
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
    /// The layout the message's fields `(name, offset, foxglove.NumericType)` declare: `x`,
    /// `y` (and `z`) by name, the radial velocity as `velocity`, `radial_velocity`, `doppler`
    /// or `v_r`, the intensity as `intensity`, `rcs`, `power` or `snr`; every field inside
    /// the stride.
    fn of(fields: &[(String, u32, u8)], stride: usize) -> std::result::Result<Self, String> {
        let find = |names: &[&str]| -> std::result::Result<Option<(usize, u8)>, String> {
            let Some((name, offset, ty)) = fields.iter().find(|f| names.contains(&f.0.as_str()))
            else {
                return Ok(None);
            };
            let (offset, ty) = (*offset, *ty);
            let size = match ty {
                1 | 2 => 1,
                3 | 4 => 2,
                5..=7 => 4,
                8 => 8,
                _ => {
                    return Err(format!("field {name} has unknown numeric type {ty}"));
                }
            };
            if offset as usize + size > stride {
                return Err(format!("field {name} lies outside the {stride}-byte point"));
            }
            Ok(Some((offset as usize, ty)))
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

/// A point cloud message of either kind, its points still packed.
struct Packed {
    stamp_ns: u64,
    frame_id: String,
    /// `(name, byte offset, foxglove.NumericType)`.
    fields: Vec<(String, u32, u8)>,
    stride: usize,
    data: Vec<u8>,
}

impl Packed {
    fn foxglove(payload: &[u8]) -> std::result::Result<Packed, String> {
        let msg = PointCloud::decode(payload).map_err(|e| e.to_string())?;
        Ok(Packed {
            stamp_ns: msg.timestamp.map_or(0, |t| {
                u64::from(t.sec()) * 1_000_000_000 + u64::from(t.nsec())
            }),
            frame_id: msg.frame_id,
            fields: msg
                .fields
                .iter()
                .map(|f| {
                    (
                        f.name.clone(),
                        f.offset,
                        u8::try_from(f.r#type).unwrap_or(0),
                    )
                })
                .collect(),
            stride: msg.point_stride as usize,
            data: msg.data.to_vec(),
        })
    }

    /// A ROS 2 cloud, its datatypes renumbered as `foxglove.NumericType`s (ROS counts int8,
    /// uint8, int16, uint16, int32, uint32, float32, float64; Foxglove swaps each signed and
    /// unsigned pair).
    fn ros2(payload: &[u8]) -> std::result::Result<Packed, String> {
        let m = crate::pointcloud2::decode(payload)?;
        if m.is_bigendian {
            return Err("big-endian point data is not supported".into());
        }
        let numeric = |t: u8| match t {
            1 | 3 | 5 => t + 1,
            2 | 4 | 6 => t - 1,
            other => other,
        };
        let points = m.width as usize * m.height as usize;
        if points * m.point_step as usize != m.data.len() {
            return Err(format!(
                "{} x {} points of {} bytes do not make the {} data bytes",
                m.width,
                m.height,
                m.point_step,
                m.data.len()
            ));
        }
        Ok(Packed {
            stamp_ns: m.stamp_ns,
            frame_id: m.frame_id,
            fields: m
                .fields
                .into_iter()
                .map(|(n, o, t)| (n, o, numeric(t)))
                .collect(),
            stride: m.point_step as usize,
            data: m.data,
        })
    }

    fn scan(self) -> std::result::Result<RadarScan, String> {
        let stride = self.stride;
        let layout = FieldLayout::of(&self.fields, stride)?;
        if stride == 0 || !self.data.len().is_multiple_of(stride) {
            return Err(format!(
                "{} bytes are not a whole number of {stride}-byte points",
                self.data.len()
            ));
        }
        let detections: Vec<Detection> = self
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
            return Err("a detection holds a non-finite value".into());
        }
        Ok(RadarScan {
            stamp_ns: self.stamp_ns,
            frame_id: self.frame_id,
            detections,
        })
    }
}

/// Reads the detection frames of an MCAP: its `foxglove.PointCloud` ([`write_scans_mcap`]
/// writes them) or ROS 2 `sensor_msgs/msg/PointCloud2` messages, on `/radar/points`, or on
/// the one topic that carries point clouds when that is another; their fields found by name
/// whatever their order and numeric type (`x`, `y`, `z`; `velocity`, `radial_velocity`,
/// `doppler` or `v_r`; `intensity`, `rcs`, `power` or `snr`); positions are turned back into
/// range, azimuth and elevation. Several point-cloud topics without `/radar/points` are an
/// error naming them.
pub fn read_scans_mcap(path: &Path) -> Result<Vec<RadarScan>> {
    let data = crate::input_file::read_bytes(path)?;
    if !data.starts_with(mcap::MAGIC) {
        return Err(IoError::at(path, 0, "not an MCAP file (bad magic)"));
    }
    let mut topics: BTreeMap<String, Vec<RadarScan>> = BTreeMap::new();
    crate::mcap_file::records::for_each_message(&data, path, |channel, seq, payload| {
        let packed = match channel.schema.as_str() {
            "foxglove.PointCloud" => Packed::foxglove(payload),
            crate::pointcloud2::SCHEMA if channel.message_encoding == "cdr" => {
                Packed::ros2(payload)
            }
            _ => return Ok(()),
        };
        let topic = &channel.topic;
        let scan = packed
            .and_then(Packed::scan)
            .map_err(|p| IoError::format(path, format!("{topic} message {seq}: {p}")))?;
        topics.entry(topic.clone()).or_default().push(scan);
        Ok(())
    })?;
    if let Some(scans) = topics.remove(TOPIC) {
        return Ok(scans);
    }
    match topics.len() {
        0 => Ok(Vec::new()),
        1 => Ok(topics.into_values().next().unwrap_or_default()),
        _ => Err(IoError::format(
            path,
            format!(
                "point clouds on {} and no {TOPIC}: which is the radar's is not known",
                topics.keys().cloned().collect::<Vec<_>>().join(", ")
            ),
        )),
    }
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
        // The header in quotes, as a spreadsheet saves it, reads alike.
        let text = std::fs::read_to_string(&f).unwrap();
        let quoted = text.replace(HEADER, &format!("\"{}\"", HEADER.replace(',', "\",\"")));
        assert_ne!(quoted, text);
        let q = dir.path().join("quoted.csv");
        std::fs::write(&q, quoted).unwrap();
        assert_eq!(read_scan_csv(&q).unwrap().detections, back.detections);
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
        // A ROS 2 bag's PointCloud2 on a driver's own topic: float32 x y z, float32
        // "doppler", uint16 "snr" (ROS datatype 4), 18-byte points.
        let ros = dir.path().join("ros2.mcap");
        let mut data = Vec::new();
        for (x, v, snr) in [(2.0f32, -0.5f32, 300u16), (3.0, 0.25, 12)] {
            for f in [x, 1.0, 0.5, v] {
                data.extend_from_slice(&f.to_le_bytes());
            }
            data.extend_from_slice(&snr.to_le_bytes());
        }
        let cloud = crate::pointcloud2::PointCloud2 {
            stamp_ns: 1_700_000_000_100_000_000,
            frame_id: "ti_mmwave".into(),
            width: 2,
            height: 1,
            fields: ["x", "y", "z", "doppler"]
                .iter()
                .enumerate()
                .map(|(k, n)| ((*n).to_owned(), 4 * k as u32, 7))
                .chain([("snr".to_owned(), 16, 4)])
                .collect(),
            is_bigendian: false,
            point_step: 18,
            data: data.clone(),
        };
        let write_ros = |cloud: &crate::pointcloud2::PointCloud2| {
            write_atomic(&ros, |file| {
                let mut out = Out::create(file, &ros)?;
                let schema = out
                    .w
                    .add_schema(crate::pointcloud2::SCHEMA, "ros2msg", b"# PointCloud2")
                    .map_err(out.err())?;
                let ch = out
                    .w
                    .add_channel(
                        schema,
                        "/ti_mmwave/radar_scan_pcl",
                        "cdr",
                        &Default::default(),
                    )
                    .map_err(out.err())?;
                out.message(ch, cloud.stamp_ns, &crate::pointcloud2::encode(cloud))?;
                out.w.finish().map_err(out.err())?;
                Ok(())
            })
            .unwrap()
        };
        write_ros(&cloud);
        let s = read_scans_mcap(&ros).unwrap();
        assert_eq!((s.len(), s[0].stamp_ns), (1, 1_700_000_000_100_000_000));
        let d = s[0].detections[0];
        assert!((d.position() - nalgebra::Point3::new(2.0, 1.0, 0.5)).norm() < 1e-6);
        assert_eq!((d.radial_velocity, d.intensity), (-0.5, 300.0));
        // Points that do not fill the declared width are refused, naming the topic.
        let short = crate::pointcloud2::PointCloud2 { width: 3, ..cloud };
        write_ros(&short);
        let e = read_scans_mcap(&ros).unwrap_err().to_string();
        assert!(
            e.contains("/ti_mmwave/radar_scan_pcl message") && e.contains("do not make"),
            "{e}"
        );
        std::fs::write(&f, "range,az\n1,2\n").unwrap();
        assert!(
            read_scan_csv(&f)
                .unwrap_err()
                .to_string()
                .contains("frame.csv")
        );
    }
}
