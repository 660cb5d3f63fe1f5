//! Tests of `fusemap_core::radar` (src/radar.rs).

use fusemap_core::radar::*;
use nalgebra::Point3;
use num_complex::Complex32;

fn iwr6843_like() -> ChirpConfig {
    ChirpConfig {
        start_frequency_hz: 60e9,
        slope_hz_per_s: 60e12,
        sample_rate_hz: 10e6,
        samples: 256,
        idle_time_s: 7e-6,
        ramp_end_time_s: 30e-6,
        adc_start_time_s: 3e-6,
    }
}

#[test]
fn resolution_follows_c_over_two_b() {
    let c = iwr6843_like();
    c.validate().unwrap();
    // B = 60e12 * 25.6e-6 = 1.536 GHz -> c / 2B = 9.76 cm.
    assert!((c.bandwidth_hz() - 1.536e9).abs() < 1.0);
    assert!((c.range_resolution_m() - 0.097_587).abs() < 1e-5);
    assert!((c.max_range_m() - 24.98).abs() < 0.01);
    let bad = ChirpConfig { samples: 1024, ..c };
    assert!(bad.validate().is_err());
}

#[test]
fn cube_checks_its_shape_and_indexes_row_major() {
    let layout = CubeLayout::Scan {
        positions: 2,
        tx: 2,
        rx: 3,
        samples: 4,
    };
    assert!(RadarCube::new(layout, vec![Complex32::new(0.0, 0.0); 47]).is_err());
    let data = (0..48).map(|i| Complex32::new(i as f32, 0.0)).collect();
    let cube = RadarCube::new(layout, data).unwrap();
    assert_eq!(cube.scan_samples(1, 0, 2).unwrap()[0].re, 32.0);
    assert!(cube.scan_samples(2, 0, 0).is_none());
}

#[test]
fn virtual_channels_are_tx_rx_midpoints() {
    let g = ArrayGeometry {
        tx: vec![Point3::origin(), Point3::new(0.0, 0.01, 0.0)],
        rx: vec![Point3::new(0.0, 0.002, 0.0)],
    };
    let v = g.virtual_channels();
    assert_eq!(v.len(), 2);
    assert!((v[1].y - 0.006).abs() < 1e-15);
    let d = Detection {
        range: 2.0,
        azimuth: std::f64::consts::FRAC_PI_2,
        elevation: 0.0,
        radial_velocity: 0.0,
        intensity: 1.0,
    };
    assert!((d.position() - Point3::new(0.0, 2.0, 0.0)).norm() < 1e-12);
}
