//! Tests of `fusemap_radar_odometry::platform` (src/platform.rs).

use fusemap_core::Pose;
use fusemap_radar_odometry::ego_velocity::{EgoSettings, ego_velocity};
use fusemap_radar_odometry::frames::{Detection, Frame};
use fusemap_radar_odometry::platform::*;
use fusemap_radar_odometry::twist::se2_exp;
use nalgebra::{Point2, Point3, Vector3};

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
