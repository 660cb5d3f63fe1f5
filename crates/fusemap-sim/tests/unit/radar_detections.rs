//! Tests of `fusemap_sim::radar::detections` (src/radar/detections.rs).

use fusemap_sim::bvh::Bvh;
use fusemap_sim::geometry::Geometry;
use fusemap_sim::radar::detections::*;
use fusemap_sim::scene::Scene;
use nalgebra::Vector3;

const CORRIDOR: &str = r#"
name = "corridor"
[[materials]]
id = 1
name = "cement"
class = "concrete"
colour = [1, 1, 1]
albedo = [0.5, 0.5, 0.5]
radar = "concrete"
roughness_mm = 1.0
[room]
size = [20.0, 2.5, 3.0]
floor = "cement"
ceiling = "cement"
walls = "cement"
[[boxes]]
material = "cement"
min = [6.0, 0.0, 0.0]
max = [6.3, 0.3, 3.0]
[radar]
array = "iwr6843isk"
mount = { translation = [0.1, 0.0, 0.0] }
chirp = { start_frequency_hz = 60e9, slope_hz_per_s = 30e12, sample_rate_hz = 5e6, samples = 128, idle_time_s = 10e-6, ramp_end_time_s = 30e-6, adc_start_time_s = 2e-6 }
max_range_m = 10.0
[odometry]
waypoints = [[1.0, 1.25], [10.0, 1.25], [12.0, 1.8]]
speed_mps = 1.2
height_m = 1.0
frame_rate_hz = 5.0
clutter_per_frame = 0.0
ghost_probability = 0.0
miss_probability = 0.0
range_noise_m = 0.0
angle_noise_deg = 0.0
velocity_noise_mps = 0.0
"#;

#[test]
fn static_doppler_is_the_projection_of_the_platform_velocity() {
    let scene = Scene::parse(CORRIDOR, "t").unwrap();
    let g = Geometry::of_scene(&scene);
    let bvh = Bvh::new(&g);
    let def = scene.odometry.as_ref().unwrap();
    let run = run(&scene, &g, &bvh, def, 0, 1).unwrap();
    assert!(run.scans.len() > 40);
    let mut checked = 0;
    for (scan, sample) in run.scans.iter().zip(run.truth.samples()).step_by(5) {
        let t = scan.stamp_ns as f64 * 1e-9;
        let radar_at = |t: f64| def.platform(t) * scene.radar.as_ref().unwrap().mount.pose();
        let v =
            (radar_at(t + 1e-3).translation.vector - radar_at(t - 1e-3).translation.vector) / 2e-3;
        let v_local = sample.pose.rotation.inverse() * v;
        for d in &scan.detections {
            let u = Vector3::new(
                d.elevation.cos() * d.azimuth.cos(),
                d.elevation.cos() * d.azimuth.sin(),
                d.elevation.sin(),
            );
            assert!(
                (d.radial_velocity + v_local.dot(&u)).abs() < 1e-6,
                "{} vs {}",
                d.radial_velocity,
                -v_local.dot(&u)
            );
            checked += 1;
        }
    }
    assert!(checked > 200, "{checked}");
    // The platform moves at the commanded speed on the straight part.
    let p0 = run.truth.samples()[5].pose.translation.vector;
    let p1 = run.truth.samples()[15].pose.translation.vector;
    assert!(((p1 - p0).norm() / 2.0 - 1.2).abs() < 1e-9);
}
