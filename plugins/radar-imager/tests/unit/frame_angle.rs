//! Tests of `fusemap_radar_imager::frame_angle` (src/frame_angle.rs).

use fusemap_core::radar::ArrayGeometry;
use fusemap_radar_imager::cs_amp::AmpSettings;
use fusemap_radar_imager::frame_angle::*;
use nalgebra::{Point3, Vector3};
use num_complex::Complex32;

/// The far-field channels of a unit plane wave from `(az, el)`: phase `-k (tx + rx) . u`.
fn plane_wave(array: &ArrayGeometry, lambda: f64, az: f64, el: f64) -> Vec<Complex32> {
    let u = Vector3::new(el.cos() * az.cos(), el.cos() * az.sin(), el.sin());
    let k = std::f64::consts::TAU / lambda;
    array
        .tx
        .iter()
        .flat_map(|t| array.rx.iter().map(move |r| (t.coords + r.coords).dot(&u)))
        .map(|s| {
            let (sin, cos) = (-k * s).sin_cos();
            Complex32::new(cos as f32, sin as f32)
        })
        .collect()
}

#[test]
fn a_plane_wave_is_found_in_azimuth_and_elevation() {
    let array = fusemap_sim::radar::arrays::iwr6843isk();
    let lambda = SPEED / 60.5e9;
    for method in [
        AngleMethod::Fft { bins: 256 },
        AngleMethod::Amp {
            grid: 16,
            settings: AmpSettings::for_channels(8),
        },
    ] {
        let est = AngleEstimator::new(&array, lambda, method).unwrap();
        assert!(est.has_elevation());
        for (az, el) in [(0.3, 0.1), (-0.5, -0.2), (0.0, 0.0), (0.9, 0.05)] {
            let x = plane_wave(&array, lambda, az, el);
            let d = est.directions(&x, 1, 10.0).unwrap();
            assert_eq!(d.len(), 1, "{method:?}");
            // Noise-free: the FFT peak's parabola is good to a few mrad at 256 bins.
            assert!(
                (d[0].azimuth - az).abs() < 0.01 && (d[0].elevation - el).abs() < 0.01,
                "{method:?} ({az}, {el}) -> {:?}",
                d[0]
            );
        }
    }
}

#[test]
fn arrays_without_a_line_are_refused() {
    let array = ArrayGeometry {
        tx: vec![Point3::origin()],
        rx: vec![Point3::origin()],
    };
    assert!(AngleEstimator::new(&array, 0.005, AngleMethod::Fft { bins: 64 }).is_err());
    let ok = fusemap_sim::radar::arrays::iwr6843isk();
    assert!(AngleEstimator::new(&ok, 0.005, AngleMethod::Fft { bins: 6 }).is_err());
}

const SPEED: f64 = fusemap_core::radar::SPEED_OF_LIGHT;
