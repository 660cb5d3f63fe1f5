//! Several radars on one platform, combined into one scan a cycle in the platform frame. Each
//! radar's detections are moved by its mounting pose (`p_platform = T_mount * p_radar`) and
//! keep where their radar sits, so the Doppler of each is read along its own line of sight
//! ([`crate::frames::Detection::direction`]); the ego-velocity found is then the platform's
//! (exactly so while it does not turn: a turn rate `w` adds `w x t` at a radar mounted at
//! `t`, about 0.03 m/s at 0.1 rad/s and 0.3 m, inside the static-point threshold).
//!
//! Frames of different radars whose stamps lie within `window_ns` of a cycle's first make that
//! cycle, one frame per radar at most, stamped with the mean of their stamps.

use crate::frames::{Detection, Frame};
use fusemap_core::{CoreError, Pose, Result};

/// One radar of the platform: its name (for errors), its mounting pose on the platform and
/// its frames in time order.
#[derive(Debug, Clone, PartialEq)]
pub struct MountedRadar {
    pub name: String,
    pub mount: Pose,
    pub frames: Vec<Frame>,
}

/// The platform scans of `radars`, in time order.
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
        if cycle.is_empty() {
            return;
        }
        let stamp = cycle.iter().map(|c| c.0 as u128).sum::<u128>() / cycle.len() as u128;
        let detections = cycle
            .iter()
            .flat_map(|(_, i, f)| {
                let mount = radars[*i].mount;
                f.detections.iter().map(move |d| Detection {
                    position: mount * d.position,
                    sensor: mount * d.sensor,
                    ..*d
                })
            })
            .collect();
        out.push(Frame {
            stamp_ns: stamp as u64,
            detections,
        });
        cycle.clear();
    };
    for item in all {
        let fits = cycle
            .first()
            .is_some_and(|first| item.0 - first.0 <= window_ns)
            && !cycle.iter().any(|c| c.1 == item.1);
        if !fits {
            close(&mut cycle, &mut out);
        }
        cycle.push(item);
    }
    close(&mut cycle, &mut out);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ego_velocity::{EgoSettings, ego_velocity};
    use nalgebra::{Point3, Vector3};

    /// Two radars, one looking forward from the front, one looking left from the left side,
    /// see static points while the platform drives at (1.0, 0.2) m/s without turning: the
    /// combined scans hold the points where they are on the platform, and the ego-velocity of
    /// a combined scan is the platform's.
    #[test]
    fn two_radars_make_one_platform_scan() {
        let v = Vector3::new(1.0, 0.2, 0.0);
        let mounts = [
            Pose::new(Vector3::new(0.4, 0.0, 0.3), Vector3::zeros()),
            Pose::new(
                Vector3::new(0.0, 0.25, 0.3),
                Vector3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2),
            ),
        ];
        // Static points around the platform (in its frame at this instant).
        let points: Vec<Point3<f64>> = (0..30)
            .map(|i| {
                let a = i as f64 * 0.21;
                Point3::new(
                    3.0 * a.cos() + 0.5,
                    3.0 * a.sin(),
                    0.3 + 0.1 * (i % 3) as f64,
                )
            })
            .collect();
        let radar = |k: usize, stamp_ns: u64| {
            let m = mounts[k];
            let detections = points
                .iter()
                .map(|p| m.inverse() * p)
                .filter(|q| q.x > 0.1)
                .map(|q| {
                    let u = q.coords.normalize();
                    Detection::new(q, -u.dot(&(m.rotation.inverse() * v)), 5.0)
                })
                .collect();
            Frame {
                stamp_ns,
                detections,
            }
        };
        let radars = [
            MountedRadar {
                name: "front".into(),
                mount: mounts[0],
                frames: vec![radar(0, 1_000), radar(0, 101_000)],
            },
            MountedRadar {
                name: "left".into(),
                mount: mounts[1],
                frames: vec![radar(1, 3_000), radar(1, 103_000)],
            },
        ];
        let scans = combine(&radars, 10_000).unwrap();
        assert_eq!(scans.len(), 2);
        assert_eq!(scans[0].stamp_ns, 2_000);
        let n = radars[0].frames[0].detections.len() + radars[1].frames[0].detections.len();
        assert_eq!(scans[0].detections.len(), n);
        for d in &scans[0].detections {
            assert!(points.iter().any(|p| (p - d.position).norm() < 1e-12));
        }
        let settings = EgoSettings {
            threshold_mps: 1e-6,
            ..EgoSettings::default()
        };
        let e = ego_velocity(&scans[0].detections, &settings, 0).unwrap();
        assert!((e.velocity - v).norm() < 1e-9, "{}", e.velocity);
        // Out of the window: each radar's frame is its own cycle.
        assert_eq!(combine(&radars, 1_000).unwrap().len(), 4);
        let none = MountedRadar {
            name: "rear".into(),
            mount: Pose::identity(),
            frames: Vec::new(),
        };
        let e = combine(&[none], 1_000).unwrap_err().to_string();
        assert!(e.contains("radar rear"), "{e}");
    }
}
