//! Several radars on one platform, combined into one scan a cycle in the platform frame. Each
//! radar's detections are moved by its mounting pose (`p_platform = T_mount * p_radar`), and
//! keep where their radar sits and their line of sight as measured, so the Doppler of each is
//! read along its own line of sight with its own lever arm ([`crate::ego_velocity`]: the
//! yaw rate `w` adds `w z x s` at a radar mounted at `s`).
//!
//! Automotive radars fire in turn, not together: each runs its own cycle (about 75 ms for
//! the four of a RadarScenes car, drifting against each other). The rig's cycle is found from
//! the stamps ([`rig_cycle_ns`]: the shortest of the radars' median frame intervals), and a
//! platform scan gathers at most one frame of each radar within one cycle of its first,
//! stamped at its latest frame (so a scan never holds data from after its stamp). Each
//! detection carries its time offset from the scan's stamp; once the scan's ego-motion is
//! known, [`compensate`] moves it to the scan's time: a detection measured `tau` seconds
//! earlier lies at `exp(tau (v, w)) p` in the body frame of the scan's instant
//! ([`crate::twist::se2_exp`]), 0.9 m at 11.6 m/s over a whole cycle.

use crate::frames::{Detection, Frame};
use crate::twist::se2_exp;
use fusemap_core::{CoreError, Pose, Result};
use nalgebra::{Point2, Point3, Vector3};

/// One radar of the platform: its name (for errors), its mounting pose on the platform and
/// its frames in time order.
#[derive(Debug, Clone, PartialEq)]
pub struct MountedRadar {
    pub name: String,
    pub mount: Pose,
    pub frames: Vec<Frame>,
}

/// The rig's cycle from its radars' stamps: the shortest median interval between a radar's
/// consecutive frames. Fails when no radar has two frames.
pub fn rig_cycle_ns(radars: &[MountedRadar]) -> Result<u64> {
    radars
        .iter()
        .filter_map(|r| {
            let mut d: Vec<u64> = r
                .frames
                .windows(2)
                .map(|w| w[1].stamp_ns.saturating_sub(w[0].stamp_ns))
                .collect();
            d.sort_unstable();
            d.get(d.len() / 2).copied()
        })
        .filter(|&d| d > 0)
        .min()
        .ok_or_else(|| {
            CoreError::invalid(
                "platform",
                "no radar has two frames in time order: the rig's cycle cannot be found",
            )
        })
}

/// The platform scans of `radars`, in time order: frames within `window_ns` of a scan's
/// first (strictly), one per radar.
pub fn combine(radars: &[MountedRadar], window_ns: u64) -> Result<Vec<Frame>> {
    if radars.is_empty() {
        return Err(CoreError::invalid("platform", "no radars"));
    }
    if let Some(r) = radars.iter().find(|r| r.frames.is_empty()) {
        return Err(CoreError::invalid(
            format!("radar {}", r.name),
            "it has no frames",
        ));
    }
    let mut all: Vec<(u64, usize, &Frame)> = radars
        .iter()
        .enumerate()
        .flat_map(|(i, r)| r.frames.iter().map(move |f| (f.stamp_ns, i, f)))
        .collect();
    all.sort_by_key(|(stamp, i, _)| (*stamp, *i));
    let mut out: Vec<Frame> = Vec::new();
    let mut cycle: Vec<(u64, usize, &Frame)> = Vec::new();
    let close = |cycle: &mut Vec<(u64, usize, &Frame)>, out: &mut Vec<Frame>| {
        let Some(stamp) = cycle.iter().map(|c| c.0).max() else {
            return;
        };
        let detections = cycle
            .iter()
            .flat_map(|(at, i, f)| {
                let mount = radars[*i].mount;
                let offset = -((stamp - at) as f64) * 1e-9;
                f.detections.iter().map(move |d| Detection {
                    position: mount * d.position,
                    sensor: mount * d.sensor,
                    line_of_sight: mount.rotation * d.line_of_sight,
                    time_offset_s: d.time_offset_s + offset,
                    ..*d
                })
            })
            .collect();
        out.push(Frame {
            stamp_ns: stamp,
            detections,
        });
        cycle.clear();
    };
    for item in all {
        let fits = cycle
            .first()
            .is_some_and(|first| item.0 - first.0 < window_ns.max(1))
            && !cycle.iter().any(|c| c.1 == item.1);
        if !fits {
            close(&mut cycle, &mut out);
        }
        cycle.push(item);
    }
    close(&mut cycle, &mut out);
    // Two radars stamped alike close one cycle each at the same instant: keep time order.
    out.dedup_by(|b, a| {
        if a.stamp_ns == b.stamp_ns {
            a.detections.append(&mut b.detections);
            true
        } else {
            false
        }
    });
    Ok(out)
}

/// Moves each detection measured `time_offset_s` before (or after) its scan's stamp to the
/// stamp, by the platform's velocity `v` (its frame) and yaw rate `w`; the lines of sight and
/// lever arms stay as measured. The vertical velocity moves heights alike.
pub fn compensate(detections: &mut [Detection], v: Vector3<f64>, w: f64) {
    for d in detections.iter_mut().filter(|d| d.time_offset_s != 0.0) {
        let m = se2_exp(v.xy(), w, d.time_offset_s);
        let p = m * Point2::new(d.position.x, d.position.y);
        d.position = Point3::new(p.x, p.y, d.position.z + v.z * d.time_offset_s);
        d.time_offset_s = 0.0;
    }
}
