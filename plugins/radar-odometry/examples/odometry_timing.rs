//! Times the odometry per frame on frames of 500 detections (the size; the corridor
//! dataset has about 60): a radar driving at 1.2 m/s and 5 Hz along a 2.5 m corridor whose
//! walls and pillars scatter, detections with 1.5 deg angle and 0.02 m/s range-rate noise,
//! 10 % moving clutter, intensities of 10 (walls) and 25 (pillars) give or take 2. Prints milliseconds per frame for each method and the ATE.
//!
//!     cargo run --release -p fusemap-radar-odometry --example odometry_timing

use fusemap_core::{Pose, Trajectory};
use fusemap_radar_odometry::frames::{Detection, Frame};
use fusemap_radar_odometry::odometry::{Method, OdometrySettings, odometry};
use fusemap_radar_odometry::trajectory_error::ate;
use nalgebra::{Isometry2, Point2, Point3, Vector2, Vector3};
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, Normal};

fn main() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(3);
    // Scatterers: both walls every 5 cm over 60 m, pillars every 4 m.
    let mut scene: Vec<Point2<f64>> = (0..1200)
        .flat_map(|i| {
            let x = i as f64 * 0.05;
            [Point2::new(x, 0.0), Point2::new(x, 2.5)]
        })
        .collect();
    scene.extend((0..15).map(|i| Point2::new(4.0 * i as f64 + 2.0, 0.3)));
    let (angle, rate) = (
        Normal::new(0.0, 1.5f64.to_radians()).unwrap(),
        Normal::new(0.0, 0.02).unwrap(),
    );
    let (speed, dt, n) = (1.2, 0.2, 150usize);
    let mut frames = Vec::new();
    let mut truth = Trajectory::new();
    for k in 0..n {
        let t = k as f64 * dt;
        let yaw = 0.05 * (0.3 * t).sin();
        let pose = Isometry2::new(
            Vector2::new(1.0 + speed * t, 1.25 + 0.2 * (0.3 * t).sin()),
            yaw,
        );
        let v_world = Vector2::new(speed, 0.2 * 0.3 * (0.3 * t).cos());
        let v_radar = pose.rotation.inverse() * v_world;
        let stamp_ns = 1_000_000_000 + (t * 1e9) as u64;
        // Walls return about 10, pillars 25 (intensity units).
        let visible: Vec<(Point2<f64>, f64)> = scene
            .iter()
            .enumerate()
            .map(|(i, p)| (pose.inverse() * p, if i < 2400 { 10.0 } else { 25.0 }))
            .filter(|(p, _)| p.x > 0.3 && p.coords.norm() < 12.0 && p.y.atan2(p.x).abs() < 1.0)
            .collect();
        let mut detections = Vec::with_capacity(500);
        for i in 0..500 {
            let moving = i % 10 == 0;
            let (p, level) = visible[rng.gen_range(0..visible.len())];
            let (r, az) = (p.coords.norm(), p.y.atan2(p.x) + angle.sample(&mut rng));
            let u = Vector2::new(az.cos(), az.sin());
            let rr = -u.dot(&v_radar) + rate.sample(&mut rng) + if moving { 0.8 } else { 0.0 };
            detections.push(Detection::new(
                Point3::new(r * az.cos(), r * az.sin(), 0.0),
                rr,
                level + rng.gen_range(-2.0..2.0),
            ));
        }
        frames.push(Frame {
            stamp_ns,
            detections,
        });
        let lifted = Pose::new(
            Vector3::new(pose.translation.x, pose.translation.y, 0.0),
            Vector3::new(0.0, 0.0, yaw),
        );
        truth.push(stamp_ns, lifted).unwrap();
    }
    for method in [
        Method::LandmarkIcp,
        Method::DopplerIcp,
        Method::Icp,
        Method::Doppler,
    ] {
        let s = OdometrySettings {
            method,
            ..OdometrySettings::default()
        };
        let start = std::time::Instant::now();
        let (est, _) = odometry(&frames, &s).unwrap();
        let ms = start.elapsed().as_secs_f64() * 1e3 / n as f64;
        let a = ate(&est, &truth).unwrap();
        println!(
            "{method:?}: {ms:.2} ms per frame of 500 detections, ATE RMSE {:.3} m",
            a.rmse
        );
    }
}
