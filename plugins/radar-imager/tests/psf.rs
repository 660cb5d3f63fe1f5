//! Point-spread functions of the 3D imagers against the resolution limits of the aperture.

mod common;

use common::*;
use fusemap_core::plugin::{RadarImager, RadarVolume, VoxelGrid};
use fusemap_core::radar::SPEED_OF_LIGHT;
use fusemap_radar_imager::backprojection::BackProjection;
use fusemap_radar_imager::range::RangeOptions;
use fusemap_radar_imager::rma::Rma;
use fusemap_radar_imager::window::Window;
use fusemap_sim::radar::arrays::iwr6843isk_vertical;
use nalgebra::Point3;

fn imagers(window: Window) -> Vec<(&'static str, Box<dyn RadarImager>)> {
    let range = RangeOptions {
        window,
        ..Default::default()
    };
    vec![
        (
            "rma",
            Box::new(Rma {
                range,
                full_band: false,
            }),
        ),
        (
            "backprojection",
            Box::new(BackProjection {
                range,
                ..Default::default()
            }),
        ),
    ]
}

/// The -3 dB widths (range, across the rail) of the volume's peak, held within 15 % of the
/// limits `want_r` and `want_c`.
fn widths_within_15_percent(name: &str, v: &RadarVolume, want_r: f64, want_c: f64) -> (f64, f64) {
    let at = peak(v);
    let range_w = half_power_width(&cut(v, at, 0)) * v.grid.voxel;
    let cross_w = half_power_width(&cut(v, at, 1)) * v.grid.voxel;
    assert!(
        (range_w / want_r - 1.0).abs() < 0.15,
        "{name} range width {range_w} against {want_r}"
    );
    assert!(
        (cross_w / want_c - 1.0).abs() < 0.15,
        "{name} cross width {cross_w} against {want_c}"
    );
    (range_w, cross_w)
}

/// A planar aperture of seed 001's shape, shortened: 101 rail positions 2 mm apart along y and
/// the 8 vertical virtual elements. With no window the -3 dB widths are 0.886 of c / 2B in
/// range and of lambda R / 2L across the 0.2 m rail (the sinc main lobe), inside the 15 % asked;
/// the peak is within a quarter wavelength of the target in all three axes.
/// (Closer than about 2.5 aperture lengths the aperture's own depth focusing narrows the range
/// lobe further, as it should.)
#[test]
fn point_spread_matches_the_resolution_limits_at_several_ranges() {
    let chirp = seed001_chirp();
    let array = iwr6843isk_vertical();
    let aperture = rail(101, 0.002);
    let lambda = chirp.centre_wavelength_m();
    let rail_length = 0.2;
    for depth in [0.6, 0.9, 1.2] {
        let target = Point3::new(depth, 0.1, -0.0012);
        let cap = capture(
            &chirp,
            &array,
            &aperture,
            &[(target, 1000.0)],
            &no_errors(&array),
            0.0,
            1,
        );
        let grid = grid_around(target, 0.001, [60, 15, 0]);
        // The 8.75 mm vertical aperture's lobe is 20-40 cm tall: its peak is located on a
        // vertical cut through the target that spans it, at 1 cm.
        let column = grid_around(target, 0.01, [0, 0, 30]);
        for (name, imager) in imagers(Window::None) {
            let v = imager.image(&cap, &grid).unwrap();
            let vertical = imager.image(&cap, &column).unwrap();
            let want_r = chirp.range_resolution_m();
            let want_c = lambda * depth / (2.0 * rail_length);
            let (range_w, cross_w) = widths_within_15_percent(name, &v, want_r, want_c);
            let mut found = refined_peak(&v);
            found.z = refined_peak(&vertical).z;
            let err = (found - target).norm();
            println!(
                "{name} at {depth} m: range {range_w:.4} (limit {want_r:.4}), cross {cross_w:.4} (limit {want_c:.4}), peak error {:.2} mm",
                err * 1e3
            );
            assert!(
                err < lambda / 4.0,
                "{name} peak off by {:?}",
                found - target
            );
        }
    }
}

/// One noise-free point target 0.5 m in front of the middle of seed 001's shortened rail (101
/// positions 2 mm apart, the ISK's 8 vertical virtual elements).
fn target_half_a_metre_out() -> (Point3<f64>, fusemap_core::radar::SarCapture) {
    let array = iwr6843isk_vertical();
    let target = Point3::new(0.5, 0.1, -0.0012);
    let cap = capture(
        &seed001_chirp(),
        &array,
        &rail(101, 0.002),
        &[(target, 1000.0)],
        &no_errors(&array),
        0.0,
        1,
    );
    (target, cap)
}

/// Peak and integrated sidelobe ratios per window, in range and cross-range: tapering must
/// lower the range sidelobes (rectangular: -13.3 dB for a far-field sinc, a little lower once the
/// near-field aperture integrates over range).
#[test]
fn windows_trade_sidelobes_for_width() {
    let (target, cap) = target_half_a_metre_out();
    let grid = grid_around(target, 0.002, [80, 10, 0]);
    for (name, _) in imagers(Window::None) {
        let mut range_pslr = Vec::new();
        for window in [Window::None, Window::Hann, Window::Taylor] {
            let imager = imagers(window)
                .into_iter()
                .find(|(n, _)| *n == name)
                .unwrap()
                .1;
            let v = imager.image(&cap, &grid).unwrap();
            let at = peak(&v);
            let (pr, ir) = sidelobe_ratios(&cut(&v, at, 0));
            let (pc, ic) = sidelobe_ratios(&cut(&v, at, 1));
            println!(
                "{name} {window:?}: range PSLR {pr:.1} dB ISLR {ir:.1} dB, cross PSLR {pc:.1} dB ISLR {ic:.1} dB"
            );
            range_pslr.push(pr);
        }
        assert!(
            range_pslr[0] > -18.0 && range_pslr[0] < -11.0,
            "{name} rect {range_pslr:?}"
        );
        assert!(
            range_pslr[1] < range_pslr[0] - 10.0,
            "{name} hann {range_pslr:?}"
        );
        assert!(
            range_pslr[2] < range_pslr[0] - 10.0,
            "{name} taylor {range_pslr:?}"
        );
    }
    let _ = SPEED_OF_LIGHT;
}

/// A taper across the aperture (back projection's `aperture_window`) does for cross-range what
/// the fast-time window does for range: the untapered rail images a point through a sinc along
/// the rail (peak sidelobe near -13 dB); a Hann or Taylor taper over the rail positions pushes
/// the sidelobes more than 10 dB lower (Taylor -33 dB, Hann -30 dB measured) and widens the main
/// lobe by the window's factor (Taylor 1.35, Hann 1.65; 1.1 to 1.8 asked).
#[test]
fn an_aperture_taper_trades_cross_range_sidelobes_for_width() {
    let (target, cap) = target_half_a_metre_out();
    let grid = grid_around(target, 0.001, [4, 60, 0]);
    let cross = |aperture_window: Window| {
        let bp = BackProjection {
            aperture_window,
            ..Default::default()
        };
        let v = bp.image(&cap, &grid).unwrap();
        let c = cut(&v, peak(&v), 1);
        (sidelobe_ratios(&c).0, half_power_width(&c))
    };
    let (rect_pslr, rect_width) = cross(Window::None);
    println!("none: cross PSLR {rect_pslr:.1} dB, width {rect_width:.2} mm");
    assert!(rect_pslr > -18.0 && rect_pslr < -11.0, "rect {rect_pslr}");
    for window in [Window::Taylor, Window::Hann] {
        let (pslr, width) = cross(window);
        println!("{window:?}: cross PSLR {pslr:.1} dB, width {width:.2} mm");
        assert!(pslr < rect_pslr - 10.0, "{window:?} {pslr} vs {rect_pslr}");
        let widening = width / rect_width;
        assert!(
            (1.1..1.8).contains(&widening),
            "{window:?} widening {widening}"
        );
    }
}

/// On a uniform planar aperture the two imagers form the same image: three targets between
/// 0.7 and 0.85 m, magnitudes compared voxel by voxel on one grid. Back projection's spreading
/// compensation is off here, because the range migration leaves amplitudes as recorded (seed
/// 001 sets the decay to 1); both then see the same 1 / (R_tx R_rx) weighting.
#[test]
fn rma_and_backprojection_agree_on_a_uniform_aperture() {
    let chirp = seed001_chirp();
    let array = iwr6843isk_vertical();
    let aperture = rail(101, 0.002);
    let targets = [
        (Point3::new(0.7, 0.05, -0.0012), 1000.0),
        (Point3::new(0.78, 0.12, -0.0012), 700.0),
        (Point3::new(0.85, 0.16, -0.0012), 1200.0),
    ];
    let cap = capture(
        &chirp,
        &array,
        &aperture,
        &targets,
        &no_errors(&array),
        0.0,
        1,
    );
    let grid = fusemap_core::plugin::VoxelGrid {
        origin: Point3::new(0.62, 0.0, -0.0012),
        voxel: 0.002,
        dims: [150, 100, 1],
    };
    let range = RangeOptions::default();
    let rma = Rma {
        range,
        full_band: false,
    }
    .image(&cap, &grid)
    .unwrap();
    let bp = BackProjection {
        range,
        compensate_spreading: false,
        ..Default::default()
    }
    .image(&cap, &grid)
    .unwrap();
    let rho = normalised_correlation(&rma, &bp);
    println!("normalised correlation of magnitudes: {rho:.4}");
    assert!(rho >= 0.95, "correlation {rho}");
}

/// A linear aperture (one transceiver pair on the 0.2 m rail) images distance from its line:
/// straight ahead its -3 dB widths are within 15 % of c / 2B in range and of lambda R / 2L
/// along the rail and its peak is within a quarter wavelength of the target; 10 cm above the
/// line the peak sits at the same distance from it, at x = sqrt(R^2 - 0.1^2).
#[test]
fn a_linear_aperture_images_distance_from_its_line() {
    let chirp = seed001_chirp();
    let array = fusemap_core::radar::ArrayGeometry {
        tx: vec![Point3::origin()],
        rx: vec![Point3::new(0.0, 0.0, 0.002)],
    };
    let aperture = rail(101, 0.002);
    let lambda = chirp.centre_wavelength_m();
    let depth = 0.9;
    // The monostatic node is the pair's midpoint, 1 mm up.
    let target = Point3::new(depth, 0.1, 0.001);
    let cap = capture(
        &chirp,
        &array,
        &aperture,
        &[(target, 1000.0)],
        &no_errors(&array),
        0.0,
        1,
    );
    let rma = Rma {
        range: RangeOptions {
            window: Window::None,
            ..Default::default()
        },
        full_band: false,
    };
    let v = rma
        .image(&cap, &grid_around(target, 0.001, [60, 15, 0]))
        .unwrap();
    let want_c = lambda * depth / (2.0 * 0.2);
    widths_within_15_percent("rma", &v, chirp.range_resolution_m(), want_c);
    let found = refined_peak(&v);
    assert!(
        (found - target).xy().norm() < lambda / 4.0,
        "peak at {found}"
    );
    let above = target + nalgebra::Vector3::new(0.0, 0.0, 0.1);
    let v = rma
        .image(&cap, &grid_around(above, 0.001, [60, 15, 0]))
        .unwrap();
    let found = refined_peak(&v);
    let want_x = (depth * depth - 0.01).sqrt();
    assert!(
        (found.x - want_x).abs() < lambda / 4.0,
        "peak above at {found}, want x {want_x}"
    );
    assert!(
        (found.y - target.y).abs() < lambda / 4.0,
        "peak above at {found}"
    );
}

/// rma's voxel phases do not depend on the grid's voxel: the range cut through a target on a
/// 5 mm grid and on a 1 mm grid with the same origin (coarse voxel j at fine voxel 5j) agree
/// in phase within 0.05 rad over the -6 dB lobe (at most 0.004 rad measured), though the coarse
/// grid's native samples along x are five times as far apart (at 1.3 mm the carrier turns by up
/// to 1.5 rad a sample, so the nearest sample's phase was 0.31 rad off).
#[test]
fn rma_phases_agree_across_voxel_sizes() {
    let chirp = seed001_chirp();
    let array = iwr6843isk_vertical();
    let target = Point3::new(0.9, 0.1, -0.0012);
    let cap = capture(
        &chirp,
        &array,
        &rail(101, 0.002),
        &[(target, 1000.0)],
        &no_errors(&array),
        0.0,
        1,
    );
    let fine = grid_around(target, 0.001, [60, 0, 0]);
    let coarse = VoxelGrid {
        voxel: 0.005,
        dims: [25, 1, 1],
        ..fine
    };
    let rma = Rma::default();
    let (f, c) = (
        rma.image(&cap, &fine).unwrap(),
        rma.image(&cap, &coarse).unwrap(),
    );
    let top = f.data().iter().map(|v| v.norm()).fold(0.0, f32::max);
    let mut compared = 0;
    for (j, cv) in c.data().iter().enumerate() {
        let fv = f.data()[5 * j];
        if fv.norm() < 0.5 * top {
            continue;
        }
        let d = (cv.arg() - fv.arg() + std::f32::consts::PI).rem_euclid(std::f32::consts::TAU)
            - std::f32::consts::PI;
        println!("{j}: {d:.3} rad");
        assert!(d.abs() < 0.05, "voxel {j}: phases differ by {d} rad");
        compared += 1;
    }
    assert!(compared >= 3, "{compared} voxels in the lobe");
}
