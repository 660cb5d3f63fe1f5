//! Radar detection frames: a frame's detections in the radar frame with their range rates
//! and intensities, from CSV ([`crate::frames_csv`]) or from a decoded detection sequence
//! such as an MCAP's ([`frames_of_scans`]).

use fusemap_core::radar::RadarScan;
use fusemap_core::{CoreError, Result};
use nalgebra::{Point3, Vector3};

/// One detection in the radar frame (x forward, y left, z up), or in a platform's frame when
/// several radars' scans are combined ([`crate::platform`]).
///
/// The Doppler geometry (`sensor`, `line_of_sight`) is kept as it was when the detection was
/// measured, in the body frame of that instant, while `position` may be moved to the scan's
/// time by the ego-motion ([`crate::platform::compensate`]): the range rate relates the body's
/// velocity at its own instant to its own line of sight.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Detection {
    pub position: Point3<f64>,
    /// Where the radar that saw it sits, in the same frame (the origin in the radar's own):
    /// the lever arm of the yaw rate in the Doppler model.
    pub sensor: Point3<f64>,
    /// The unit line of sight from the radar to the detection when measured; zero for a
    /// detection at range 0, which has none and never counts as static.
    pub line_of_sight: Vector3<f64>,
    /// Range rate, m/s (positive moving away).
    pub radial_velocity: f64,
    pub intensity: f64,
    /// When it was measured, seconds relative to its frame's stamp (0 but for detections of
    /// a platform scan's other radars, which fired earlier in the cycle).
    pub time_offset_s: f64,
}

impl Detection {
    /// A detection in the frame of the radar that saw it.
    pub fn new(position: Point3<f64>, radial_velocity: f64, intensity: f64) -> Detection {
        let range = position.coords.norm();
        Detection {
            position,
            sensor: Point3::origin(),
            line_of_sight: if range > 0.0 {
                position.coords / range
            } else {
                Vector3::zeros()
            },
            radial_velocity,
            intensity,
            time_offset_s: 0.0,
        }
    }

    /// The unit line of sight from the radar to the detection (zero when it has none).
    pub fn direction(&self) -> Vector3<f64> {
        self.line_of_sight
    }

    /// Whether the detection has a line of sight its range rate can be read along.
    pub fn has_direction(&self) -> bool {
        self.line_of_sight.norm_squared() > 0.5
    }
}

/// One frame of detections.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    pub stamp_ns: u64,
    pub detections: Vec<Detection>,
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
                .map(|d| Detection::new(d.position(), d.radial_velocity, d.intensity))
                .collect(),
        })
        .collect();
    in_time_order(frames, |k| format!("message {k}"))
}

/// `frames` if every stamp follows the one before; `name(k)` names frame `k` in the error.
pub fn in_time_order(frames: Vec<Frame>, name: impl Fn(usize) -> String) -> Result<Vec<Frame>> {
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
