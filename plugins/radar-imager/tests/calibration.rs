//! Channel calibration from a corner-reflector capture.

mod common;

use common::*;
use fusemap_core::plugin::RadarImager;
use fusemap_core::radar::SPEED_OF_LIGHT;
use fusemap_radar_imager::backprojection::BackProjection;
use fusemap_radar_imager::calibration::ChannelCalibration;
use fusemap_radar_imager::range::matched_phase_turns;
use fusemap_sim::radar::arrays::iwr6843isk_vertical;
use fusemap_sim::radar::signal::ChannelErrors;
use nalgebra::Point3;
use rand::SeedableRng;

fn wrap_deg(d: f64) -> f64 {
    (d + 180.0).rem_euclid(360.0) - 180.0
}

/// Injected errors of 1 dB, 10 degrees and 2 mm (standard deviations) on the 8 channels; a
/// reflector of 1000 ADC units at 1 m seen over 11 positions at 40 dB per-sample SNR. The
/// phase at the band centre (injected phase plus the offset's `2 pi f_c 2 delta / c`) must come
/// back within 1 degree and the gain within 0.5 dB, and the calibrated image's sidelobes within
/// 1 dB of the error-free image's.
#[test]
fn calibration_recovers_injected_channel_errors() {
    let chirp = seed001_chirp();
    let array = iwr6843isk_vertical();
    let mut rng = rand::rngs::StdRng::seed_from_u64(7);
    let errors = ChannelErrors::random(8, 1.0, 10.0, 0.002, &mut rng);
    let reflector = Point3::new(1.0, 0.01, 0.003);
    let noise = 1000.0 / 10f64.powf(40.0 / 20.0);
    let cal_capture = capture(
        &chirp,
        &array,
        &rail(11, 0.002),
        &[(reflector, 1000.0)],
        &errors,
        noise,
        2,
    );
    let cal = ChannelCalibration::estimate(&cal_capture, &reflector).unwrap();
    let centre_deg = |delta: f64| 360.0 * matched_phase_turns(&chirp, 2.0 * delta).rem_euclid(1.0);
    let mean_gain = errors.gain.iter().sum::<f64>() / 8.0;
    let truth = |c: usize| wrap_deg(errors.phase[c].to_degrees() + centre_deg(errors.range[c]));
    for (c, ch) in cal.channels.iter().enumerate() {
        let got = wrap_deg(
            ch.phase_deg + centre_deg(ch.range_offset_m)
                - centre_deg(cal.channels[0].range_offset_m),
        );
        let want = wrap_deg(truth(c) - truth(0));
        assert!(
            wrap_deg(got - want).abs() < 1.0,
            "channel {c}: phase {got} vs {want}"
        );
        let db = 20.0 * (ch.gain / (errors.gain[c] / mean_gain)).log10();
        assert!(db.abs() < 0.5, "channel {c}: gain off by {db} dB");
        assert!(
            (ch.range_offset_m - errors.range[c]).abs() < 5e-4,
            "channel {c}: range {} vs {}",
            ch.range_offset_m,
            errors.range[c]
        );
    }
    // Images of a point target: error-free, with the errors, with the errors calibrated out.
    let target = Point3::new(0.8, 0.1, 0.004);
    let ap = rail(101, 0.002);
    let grid = grid_around(target, 0.002, [40, 15, 0]);
    let bp = BackProjection::default();
    let side = |errs: &ChannelErrors, calibrate: bool| {
        let mut cap = capture(&chirp, &array, &ap, &[(target, 1000.0)], errs, 0.0, 3);
        if calibrate {
            cap = cal.apply(&cap).unwrap();
        }
        let v = bp.image(&cap, &grid).unwrap();
        let at = peak(&v);
        sidelobe_ratios(&cut(&v, at, 0))
            .0
            .max(sidelobe_ratios(&cut(&v, at, 1)).0)
    };
    let clean = side(&no_errors(&array), false);
    let raw = side(&errors, false);
    let fixed = side(&errors, true);
    println!(
        "peak sidelobe: clean {clean:.2} dB, with errors {raw:.2} dB, calibrated {fixed:.2} dB"
    );
    assert!(
        (fixed - clean).abs() < 1.0,
        "calibrated {fixed} vs clean {clean}"
    );
    let _ = SPEED_OF_LIGHT;
}

#[test]
fn calibration_refuses_mismatched_captures() {
    let chirp = seed001_chirp();
    let array = iwr6843isk_vertical();
    let cap = capture(
        &chirp,
        &array,
        &rail(2, 0.002),
        &[(Point3::new(1.0, 0.0, 0.0), 1000.0)],
        &no_errors(&array),
        1.0,
        1,
    );
    let cal = ChannelCalibration::estimate(&cap, &Point3::new(1.0, 0.0, 0.0)).unwrap();
    let mut small = array.clone();
    small.tx.truncate(1);
    let other = capture(
        &chirp,
        &small,
        &rail(2, 0.002),
        &[],
        &ChannelErrors::none(4),
        1.0,
        1,
    );
    assert!(
        cal.apply(&other)
            .unwrap_err()
            .to_string()
            .contains("8 channels")
    );
    assert!(ChannelCalibration::estimate(&cap, &Point3::new(f64::NAN, 0.0, 0.0)).is_err());
    assert!(ChannelCalibration::estimate(&cap, &Point3::new(50.0, 0.0, 0.0)).is_err());
}
