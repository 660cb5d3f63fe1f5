//! Back projection's per-contribution weights on simulated captures: the element pattern
//! undone, and overlapping virtual channels equalised (seed 002 section 4.1).

mod common;

use common::*;
use fusemap_core::plugin::RadarImager;
use fusemap_core::radar::ArrayGeometry;
use fusemap_radar_imager::backprojection::BackProjection;
use fusemap_sim::radar::arrays::iwr6843isk_vertical;
use nalgebra::Point3;

/// The peak magnitude of `imager`'s image of `cap` in a small grid around `at`.
fn peak_near(
    imager: &BackProjection,
    cap: &fusemap_core::radar::SarCapture,
    at: Point3<f64>,
) -> f64 {
    let v = imager
        .image(cap, &grid_around(at, 0.004, [6, 6, 2]))
        .unwrap();
    v.magnitudes()
        .into_iter()
        .map(f64::from)
        .fold(0.0, f64::max)
}

/// Two equal targets, one on boresight and one 40 degrees off it, seen through elements of
/// one-way gain `cos^2`: the off-axis echo is `cos(40)^4` (-9.3 dB) weaker than isotropic
/// elements would give. Undoing the pattern (`element_pattern = 2`) must give the isotropic
/// ratio within 0.5 dB (what is left is the angles' spread over the aperture, under 2 degrees
/// here); leaving it gives that ratio 9.3 dB lower within 0.5 dB.
#[test]
fn the_element_pattern_is_undone() {
    let chirp = seed001_chirp();
    let array = iwr6843isk_vertical();
    let aperture = rail(41, 0.002);
    // The rail spans y = 0 to 0.08 m; both targets 0.8 m from its middle.
    let on = Point3::new(0.8, 0.04, 0.0);
    let th = 40f64.to_radians();
    let off = Point3::new(0.8 * th.cos(), 0.04 + 0.8 * th.sin(), 0.0);
    let targets = [(on, 1000.0), (off, 1000.0)];
    let errors = no_errors(&array);
    let iso = patterned_capture(&chirp, &array, &aperture, &targets, &errors, 0.0, 1, 0.0);
    let patterned = patterned_capture(&chirp, &array, &aperture, &targets, &errors, 0.0, 1, 2.0);
    let db = |imager: &BackProjection, cap| {
        20.0 * (peak_near(imager, cap, off) / peak_near(imager, cap, on)).log10()
    };
    let plain = BackProjection::default();
    let undone = BackProjection {
        element_pattern: 2.0,
        ..Default::default()
    };
    let reference = db(&plain, &iso);
    let left = db(&plain, &patterned);
    let fixed = db(&undone, &patterned);
    let loss = 40.0 * th.cos().log10() * 2.0;
    println!("isotropic {reference:.2} dB, pattern left {left:.2} dB, undone {fixed:.2} dB");
    assert!((fixed - reference).abs() < 0.5, "{fixed} vs {reference}");
    assert!(
        (left - reference - loss).abs() < 0.5,
        "{left} vs {reference} {loss}"
    );
}

/// Seed 002's equalisation: a TX listed twice puts two pairs on each of its virtual places.
/// Equalised, the image is the one of the array without the copy (to float rounding, 1e-5 of
/// its norm); without it, that TX's places weigh double: a third of the image more at the
/// peak's ((2 + 1) / 2 of the single array's sum) and off by a third or more in norm.
#[test]
fn coincident_channels_count_once() {
    let chirp = seed001_chirp();
    let single = iwr6843isk_vertical();
    let doubled = ArrayGeometry {
        tx: vec![single.tx[0], single.tx[0], single.tx[1]],
        rx: single.rx.clone(),
    };
    let aperture = rail(21, 0.002);
    let target = [(Point3::new(0.7, 0.02, 0.003), 1000.0)];
    let grid = grid_around(Point3::new(0.7, 0.02, 0.0), 0.004, [8, 8, 4]);
    let image = |array: &ArrayGeometry, equalise: bool| {
        let cap = capture(&chirp, array, &aperture, &target, &no_errors(array), 0.0, 2);
        BackProjection {
            equalise_channels: equalise,
            ..Default::default()
        }
        .image(&cap, &grid)
        .unwrap()
    };
    let want = image(&single, true);
    let off_by = |v: &fusemap_core::plugin::RadarVolume| {
        let d: f64 = v
            .data()
            .iter()
            .zip(want.data())
            .map(|(a, b)| f64::from((a - b).norm_sqr()))
            .sum();
        let n: f64 = want.data().iter().map(|b| f64::from(b.norm_sqr())).sum();
        (d / n).sqrt()
    };
    let same = off_by(&image(&doubled, true));
    let unequal = off_by(&image(&doubled, false));
    println!("equalised {same:.2e}, not {unequal:.3}");
    assert!(same < 1e-5, "{same}");
    assert!(unequal > 0.33, "{unequal}");
}
