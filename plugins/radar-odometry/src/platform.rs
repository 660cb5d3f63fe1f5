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
        assert_eq!(rig_cycle_ns(&radars).unwrap(), 100_000);
        let scans = combine(&radars, 10_000).unwrap();
        assert_eq!(scans.len(), 2);
        assert_eq!(scans[0].stamp_ns, 3_000);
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

    /// A car turning at 0.3 rad/s at 12 m/s, with three radars at its front (mounted at
    /// x = 3.7 m, looking ahead, left and right), each firing every 75 ms, 25 ms apart: the
    /// rig's cycle comes from the stamps, each platform scan holds one frame of each radar
    /// stamped at the latest, the Doppler gives (v_x, v_y, w) through the lever arms (and
    /// with v_y held at zero), and compensation puts every detection where the car sees it
    /// at the scan's stamp (exact for the constant twist simulated: 1e-9).
    #[test]
    fn staggered_radars_are_gathered_and_moved_to_the_scan_time() {
        let (v, w) = (Vector3::new(12.0, 0.0, 0.0), 0.3);
        let mounts = [0.0f64, 1.4, -1.4].map(|yaw| {
            Pose::from_parts(
                nalgebra::Translation3::new(3.7, yaw.signum() * 0.8, 0.5),
                nalgebra::UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
            )
        });
        // Static points of the world (the car starts at the origin, heading along x).
        let world: Vec<Point2<f64>> = (0..60)
            .map(|i| {
                let a = i as f64 * 0.37;
                Point2::new(10.0 + 25.0 * a.cos(), 20.0 * a.sin())
            })
            .collect();
        let car_at = |t: f64| se2_exp(v.xy(), w, t);
        let frame = |k: usize, r: usize| {
            let t = k as f64 * 0.075 + r as f64 * 0.025;
            let car = car_at(t);
            let m = mounts[r];
            let detections = world
                .iter()
                .map(|p| car.inverse() * p)
                .map(|p| m.inverse() * Point3::new(p.x, p.y, 0.5))
                .filter(|q| q.x > 0.5)
                .map(|q| {
                    let u = q.coords.normalize();
                    // The radar's velocity in its own frame: v + w z x s, turned in.
                    let s = m.translation.vector;
                    let vs = m.rotation.inverse() * (v + Vector3::new(-w * s.y, w * s.x, 0.0));
                    Detection::new(q, -u.dot(&vs), 10.0)
                })
                .collect();
            Frame {
                stamp_ns: (t * 1e9).round() as u64,
                detections,
            }
        };
        let radars: Vec<MountedRadar> = (0..3)
            .map(|r| MountedRadar {
                name: format!("radar{r}"),
                mount: mounts[r],
                frames: (0..6).map(|k| frame(k, r)).collect(),
            })
            .collect();
        let cycle = rig_cycle_ns(&radars).unwrap();
        assert_eq!(cycle, 75_000_000);
        let scans = combine(&radars, cycle).unwrap();
        assert_eq!(scans.len(), 6);
        for (k, scan) in scans.iter().enumerate() {
            assert_eq!(scan.stamp_ns, (k as f64 * 75e6 + 50e6).round() as u64);
            let settings = EgoSettings {
                threshold_mps: 1e-6,
                ..EgoSettings::default()
            };
            let e = ego_velocity(&scan.detections, &settings, scan.stamp_ns).unwrap();
            assert!((e.velocity - v).norm() < 1e-6, "{}", e.velocity);
            assert!((e.yaw_rate.unwrap() - w).abs() < 1e-6);
            // The constraint held exactly, and weighed in (the data agree with it).
            for slip in [0.0, 0.1] {
                let held = EgoSettings {
                    nonholonomic: true,
                    side_slip_mps: slip,
                    ..settings
                };
                let e = ego_velocity(&scan.detections, &held, scan.stamp_ns).unwrap();
                assert!((e.yaw_rate.unwrap() - w).abs() < 1e-6 && e.velocity.y.abs() < 1e-9);
                assert!(slip > 0.0 || e.velocity.y == 0.0);
            }
            let mut moved = scan.detections.clone();
            compensate(&mut moved, e.velocity, w);
            let car = car_at(scan.stamp_ns as f64 * 1e-9);
            for d in &moved {
                let p = car * Point2::new(d.position.x, d.position.y);
                let nearest = world
                    .iter()
                    .map(|q| (q - p).norm())
                    .fold(f64::MAX, f64::min);
                assert!(nearest < 1e-6, "{nearest}");
            }
            // Uncompensated, the first radar's points are 0.6 m off.
            let first = scan
                .detections
                .iter()
                .find(|d| d.time_offset_s < -0.04)
                .unwrap();
            let p = car * Point2::new(first.position.x, first.position.y);
            let nearest = world
                .iter()
                .map(|q| (q - p).norm())
                .fold(f64::MAX, f64::min);
            assert!(nearest > 0.3, "{nearest}");
        }
    }
}
