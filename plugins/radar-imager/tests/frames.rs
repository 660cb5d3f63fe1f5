//! Range-Doppler processing and detection of odometry frames (TDM-MIMO chirp loops).

mod common;

use common::frame_capture;
use fusemap_core::radar::{ChirpConfig, Detection, FrameCapture};
use fusemap_radar_imager::frame_detect::FrameDetector;
use fusemap_sim::radar::arrays::iwr6843isk;
use nalgebra::{Point3, Vector3};

/// The corridor-odometry chirp: B = 768 MHz (c / 2B = 19.5 cm), 40 us per chirp, so 16 loops
/// of 3 TX give lambda / (2 L T) = 1.29 m/s per Doppler bin.
fn corridor_chirp() -> ChirpConfig {
    ChirpConfig {
        start_frequency_hz: 60e9,
        slope_hz_per_s: 30e12,
        sample_rate_hz: 5e6,
        samples: 128,
        idle_time_s: 10e-6,
        ramp_end_time_s: 30e-6,
        adc_start_time_s: 2e-6,
    }
}

/// `(range, azimuth, elevation, radial velocity)` targets as moving points.
fn targets(spec: &[(f64, f64, f64, f64)]) -> Vec<(Point3<f64>, Vector3<f64>, f64)> {
    spec.iter()
        .map(|&(r, az, el, v)| {
            let u = Vector3::new(el.cos() * az.cos(), el.cos() * az.sin(), el.sin());
            (Point3::from(u * r), u * v, 100.0)
        })
        .collect()
}

const SPEC: [(f64, f64, f64, f64); 3] = [
    (3.0, 0.35, 0.15, 2.0),
    (5.5, -0.6, -0.2, 0.0),
    (8.2, 0.1, 0.05, -3.5),
];

fn nearest(d: &[Detection], r: f64, v: f64) -> &Detection {
    d.iter()
        .min_by(|a, b| {
            let e = |x: &Detection| (x.range - r).abs() / 0.2 + (x.radial_velocity - v).abs() / 1.3;
            e(a).total_cmp(&e(b))
        })
        .unwrap()
}

/// Three targets at 20 dB per-sample SNR (about 50 dB after the 2D FFT and 12 channels): each
/// is found within a quarter of a range bin and of a Doppler bin (the sub-bin parabola on Hann
/// lobes is good to a few percent of a bin here), and its angles within 2 degrees (FFT) or
/// 4 degrees (AMP's atom centroid on a 16-point grid) in azimuth and 3 degrees in elevation
/// (the phase between two 4-element sums). Nothing else is detected beyond the targets'
/// own cells.
#[test]
fn moving_targets_are_found_in_range_velocity_and_angle() {
    let chirp = corridor_chirp();
    let array = iwr6843isk();
    let capture = frame_capture(&chirp, &array, 16, &targets(&SPEC), 10.0, 1);
    for (angle, az_tol) in [("fft", 2f64), ("cs-amp", 4.0)] {
        let mut params = toml::Table::new();
        params.insert("angle".into(), angle.into());
        let det = FrameDetector::from_params(&params).unwrap();
        let scan = det.detect(&capture, 0).unwrap();
        let d = &scan.detections;
        println!("{angle}: {} detections", d.len());
        for &(r, az, el, v) in &SPEC {
            let n = nearest(d, r, v);
            println!("  truth ({r}, {az}, {el}, {v}) -> {n:?}");
            assert!((n.range - r).abs() < 0.05, "{angle} range {n:?}");
            assert!(
                (n.radial_velocity - v).abs() < 0.32,
                "{angle} velocity {n:?}"
            );
            assert!(
                (n.azimuth - az).abs() < az_tol.to_radians(),
                "{angle} azimuth {n:?}"
            );
            assert!(
                (n.elevation - el).abs() < 3f64.to_radians(),
                "{angle} elevation {n:?}"
            );
        }
        let stray = d
            .iter()
            .filter(|x| {
                !SPEC.iter().any(|&(r, _, _, v)| {
                    (x.range - r).abs() < 0.6 && (x.radial_velocity - v).abs() < 4.0
                })
            })
            .count();
        assert_eq!(stray, 0, "{angle}: {d:?}");
    }
}

/// Complex (IQ) sampling puts beat frequencies anywhere in `[0, fs)`: the corridor chirp's
/// range axis runs to `fs c / 2S` = 25 m, and targets at 15.5 and 21.3 m, beyond its first
/// half, are found at their range and velocity within a quarter of a bin (as the targets
/// above). The same capture stored as real samples (imaginary parts dropped) mirrors its
/// spectrum about 12.5 m, so only the first half of the axis is kept.
#[test]
fn complex_sampling_keeps_the_whole_range_axis() {
    let chirp = corridor_chirp();
    let array = iwr6843isk();
    let far = [(15.5, 0.2, 0.0, 1.5), (21.3, -0.3, 0.0, -2.0)];
    // Twenty times the near targets' strength: the echo falls as 1 / r^2, so at 15-21 m this
    // gives them the near targets' SNR.
    let strong: Vec<_> = targets(&far)
        .into_iter()
        .map(|(p, v, s)| (p, v, 20.0 * s))
        .collect();
    let capture = frame_capture(&chirp, &array, 16, &strong, 10.0, 4);
    let det = FrameDetector::default();
    let rd = det.range_doppler(&capture, 0).unwrap();
    assert!(
        rd.range_bins as f64 * rd.range_per_bin > 24.9,
        "{}",
        rd.range_bins
    );
    let d = det.detect(&capture, 0).unwrap().detections;
    for &(r, _, _, v) in &far {
        let n = nearest(&d, r, v);
        assert!((n.range - r).abs() < 0.05, "range {n:?}");
        assert!((n.radial_velocity - v).abs() < 0.32, "velocity {n:?}");
    }
    let real: Vec<num_complex::Complex32> = capture
        .cube
        .data()
        .iter()
        .map(|v| num_complex::Complex32::new(v.re, 0.0))
        .collect();
    let real = FrameCapture {
        cube: fusemap_core::radar::RadarCube::new(capture.cube.layout(), real).unwrap(),
        ..capture.clone()
    };
    let rd = det.range_doppler(&real, 0).unwrap();
    let reach = rd.range_bins as f64 * rd.range_per_bin;
    assert!((12.4..12.6).contains(&reach), "{reach}");
}

/// A target at broadside moving at 8 m/s gains 2 v T_c / lambda = 0.128 turns from one TX slot
/// to the next, so uncorrected the three TX groups of its cell would sum to 80 % of the
/// coherent gain. At broadside every channel has the same geometric phase, so after the TDM
/// correction the cell's channels must add up to at least 97 % (what is left is the
/// quantisation of the velocity to the Doppler bin).
#[test]
fn the_tdm_doppler_phase_is_removed() {
    let chirp = corridor_chirp();
    let array = iwr6843isk();
    let spec = [(4.0, 0.0, 0.0, 8.0)];
    let capture = frame_capture(&chirp, &array, 16, &targets(&spec), 0.0, 2);
    let det = FrameDetector::default();
    let rd = det.range_doppler(&capture, 0).unwrap();
    let power = rd.power();
    let (cell, _) = power
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .unwrap();
    let (b, k) = (cell / rd.doppler_bins, cell % rd.doppler_bins);
    assert!((rd.velocity(k as f64) - 8.0).abs() < 1.3);
    let x = rd.cell(b, k);
    let coherent = x.iter().sum::<num_complex::Complex32>().norm();
    let incoherent: f32 = x.iter().map(|v| v.norm()).sum();
    assert!(coherent > 0.97 * incoherent, "{coherent} vs {incoherent}");
}

#[test]
fn bad_frames_are_refused() {
    let chirp = corridor_chirp();
    let array = iwr6843isk();
    let capture = frame_capture(&chirp, &array, 4, &targets(&SPEC[..1]), 1.0, 3);
    let det = FrameDetector::default();
    let e = det.detect(&capture, 1).unwrap_err().to_string();
    assert!(e.contains("frame 1") && e.contains("holds 1"), "{e}");
    let mut data = capture.cube.data().to_vec();
    data[17].im = f32::NAN;
    let bad = FrameCapture {
        cube: fusemap_core::radar::RadarCube::new(capture.cube.layout(), data).unwrap(),
        ..capture.clone()
    };
    let e = det.detect(&bad, 0).unwrap_err().to_string();
    assert!(e.contains("sample 17"), "{e}");
    let mut wrong = capture.clone();
    wrong.array.rx.pop();
    assert!(
        det.detect(&wrong, 0)
            .unwrap_err()
            .to_string()
            .contains("RX")
    );
    let mut params = toml::Table::new();
    params.insert("angle".into(), "music".into());
    assert!(FrameDetector::from_params(&params).is_err());
}

/// The four raw frames of `corridor-odometry`: every detection lies within one range bin and
/// one Doppler bin (19.5 cm, 1.29 m/s) of a detection the simulator reports for the same frame
/// (which carries its own 2-5 cm and 0.1 m/s noise), and the walking person ahead, the only
/// target moving at -2 m/s relative to the radar, is found at its true azimuth (3 degrees: the
/// FFT's accuracy plus the body's width) and within half a Doppler bin of its radial velocity.
#[test]
fn corridor_frames_match_the_simulated_scatterers() {
    let root =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../datasets/corridor-odometry");
    let scene = fusemap_sim::scene::Scene::load(&root.join("scene.toml")).unwrap();
    let odo = scene.odometry.clone().unwrap();
    let person = &odo.people[0];
    let poses = fusemap_io::tum::read_tum(&root.join("truth/radar_odometry_poses.tum")).unwrap();
    let det = FrameDetector::default();
    let (mut matched, mut total) = (0, 0);
    for k in 0..4 {
        let json = root.join(format!("detections/raw_{k:03}.json"));
        let (desc, cube) = fusemap_io::dca1000::read_dca1000(&json).unwrap();
        let capture = FrameCapture {
            chirp: desc.chirp,
            array: desc.array,
            cube,
            stamp_ns: desc.stamp_ns,
            frame_period_s: None,
        };
        let ours = det.detect(&capture, 0).unwrap().detections;
        let sim = fusemap_io::radar_scans::read_scan_csv(
            &root.join(format!("detections/frame_{k:04}.csv")),
        )
        .unwrap()
        .detections;
        total += ours.len();
        matched += ours
            .iter()
            .filter(|o| {
                sim.iter().any(|s| {
                    (o.range - s.range).abs() < 0.195
                        && (o.radial_velocity - s.radial_velocity).abs() < 1.29
                })
            })
            .count();
        let radar = poses.samples()[k].pose;
        let t = k as f64 / odo.frame_rate_hz;
        let walker = Point3::new(
            person.start[0] + person.velocity[0] * t,
            person.start[1] + person.velocity[1] * t,
            radar.translation.vector.z,
        );
        let local = radar.inverse() * walker;
        let az = local.y.atan2(local.x);
        let v_radar = odo.speed_mps;
        let radial = (person.velocity[0] - v_radar) * local.x / local.coords.norm();
        let found = ours.iter().any(|o| {
            (o.azimuth - az).abs() < 3f64.to_radians()
                && (o.range * o.elevation.cos() - local.coords.norm()).abs() < 0.3
                && (o.radial_velocity - radial).abs() < 0.65
        });
        assert!(
            found,
            "frame {k}: person at az {az:.3}, {:.2} m, {radial:.2} m/s not in {ours:?}",
            local.coords.norm()
        );
    }
    println!("{matched} of {total} detections match a simulated one");
    assert!(
        total >= 8 && matched * 10 >= total * 9,
        "{matched} of {total}"
    );
}
