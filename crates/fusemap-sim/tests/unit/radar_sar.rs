//! Tests of `fusemap_sim::radar::sar` (src/radar/sar.rs).

use crate::spectrum::dft;
use fusemap_core::Pose;
use fusemap_core::radar::SPEED_OF_LIGHT;
use fusemap_sim::bvh::Bvh;
use fusemap_sim::geometry::Geometry;
use fusemap_sim::radar::sar::*;
use fusemap_sim::radar::signal::ChannelErrors;
use fusemap_sim::scene::Scene;
use nalgebra::Point3;

const SCENE: &str = r#"
name = "one reflector"
[[materials]]
id = 1
name = "alu"
class = "metal"
colour = [1, 1, 1]
albedo = [0.6, 0.6, 0.6]
radar = "metal"
[[corner_reflectors]]
material = "alu"
apex = [1.5, 0.2, 0.0]
edge = 0.05
facing = [-1.0, -0.13, 0.0]
[radar]
array = "iwr6843isk-azimuth"
mount = { translation = [0.0, 0.0, 0.0] }
chirp = { start_frequency_hz = 60e9, slope_hz_per_s = 69.813e12, sample_rate_hz = 4.48e6, samples = 256, idle_time_s = 7e-6, ramp_end_time_s = 57.26e-6, adc_start_time_s = 1e-7 }
snr_db = 80.0
[[stations]]
platform = { translation = [0.0, 0.0, 0.0] }
[[radar_scans]]
station = 0
axis = [0.0, 1.0, 0.0]
step_m = 0.002
steps = 5
"#;

#[test]
fn a_reflector_peaks_at_its_range_and_its_phase_follows_the_geometry() {
    let scene = Scene::parse(SCENE, "t").unwrap();
    let g = Geometry::of_scene(&scene);
    let bvh = Bvh::new(&g);
    let def = scene.radar.as_ref().unwrap();
    let s = scan(
        &scene,
        &g,
        &bvh,
        &scene.radar_scans[0],
        &Pose::identity(),
        &ChannelErrors::none(8),
        4,
    )
    .unwrap();
    let apex = Point3::new(1.5, 0.2, 0.0);
    let (tx, rx) = (s.array.tx[0], s.array.rx[0]);
    let spectrum = dft(s.cube.scan_samples(0, 0, 0).unwrap());
    let peak = spectrum
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.norm().total_cmp(&b.1.norm()))
        .map(|(i, _)| i)
        .unwrap();
    let tau = ((apex - tx).norm() + (rx - apex).norm()) / SPEED_OF_LIGHT;
    let bin = def.chirp.slope_hz_per_s * tau * 256.0 / def.chirp.sample_rate_hz;
    assert!((peak as f64 - bin).abs() <= 0.5, "{peak} vs {bin}");
    // Across the 8 virtual channels, the phase at the peak bin grows as 2 pi (path) / lambda
    // (the f0 tau term of the IF phase).
    let phase = |t: usize, r: usize| dft(s.cube.scan_samples(0, t, r).unwrap())[peak].arg() as f64;
    let lambda = SPEED_OF_LIGHT
        / (def.chirp.start_frequency_hz
            + def.chirp.slope_hz_per_s
                * (def.chirp.adc_start_time_s + 0.5 * def.chirp.sampling_time_s()));
    let path = |t: usize, r: usize| (apex - s.array.tx[t]).norm() + (s.array.rx[r] - apex).norm();
    let wrap = |x: f64| {
        (x + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
    };
    for (t, r) in [(0, 1), (0, 3), (1, 0), (1, 2)] {
        let got = wrap(phase(t, r) - phase(0, 0));
        let want = wrap(std::f64::consts::TAU * (path(t, r) - path(0, 0)) / lambda);
        assert!(
            wrap(got - want).abs() < 0.15,
            "channel {t},{r}: {got} vs {want}"
        );
    }
}
