//! Tests of `fusemap_radar_imager::grid_band` (src/grid_band.rs).

use fusemap_radar_imager::grid_band::*;

/// Seed 001's vertical case: nodes over 8.75 mm, a grid from -4 to +4 cm at 0.5 m. The
/// steepest line runs from the highest node to the bottom of the widened grid, and the
/// margin holds three lengths of the cut's kernel.
#[test]
fn the_band_is_the_steepest_line_from_a_node_to_the_widened_grid() {
    let k_max = 1697.0;
    let band = AxisBand::new((-0.04, 0.04), (0.0, 0.00875), 0.5, k_max);
    let sine = band.pass / (2.0 * k_max);
    let offset = 0.5 * sine / (1.0 - sine * sine).sqrt();
    let margin = offset - 0.04 - 0.00875;
    let kernel = std::f64::consts::TAU / (band.stop - band.pass);
    assert!((margin - 3.0 * kernel).abs() < 1e-9, "{margin} {kernel}");
    assert!((band.stop - 2.0 * band.pass).abs() < 1e-9);
    assert!(band.stop < 0.45 * 2.0 * k_max, "{band:?}");
    // Nodes above the grid: the line from the highest node to the grid's bottom is the
    // steeper; a thin grid (one height) is widened by the kernel alone, whatever its
    // voxel.
    let high = AxisBand::new((-0.04, 0.04), (0.1, 0.2), 0.5, k_max);
    assert!(high.pass > band.pass);
    let thin = AxisBand::new((-0.0012, -0.0012), (0.0, 0.00875), 0.9, k_max);
    let sine = thin.pass / (2.0 * k_max);
    let margin = 0.9 * sine / (1.0 - sine * sine).sqrt() - 0.00995;
    assert!(margin > 0.03, "{thin:?}: {margin}");
}

#[test]
fn a_grid_at_the_aperture_or_far_off_axis_keeps_the_visible_band() {
    let at_plane = AxisBand::new((-0.1, 0.1), (0.0, 0.01), 0.0, 1000.0);
    assert_eq!((at_plane.pass, at_plane.stop), (2000.0, 2000.0));
    let wide = AxisBand::new((-5.0, 5.0), (0.0, 0.01), 0.5, 1000.0);
    assert!(wide.pass > 1980.0 && wide.stop == 2000.0, "{wide:?}");
}

#[test]
fn the_taper_falls_smoothly_from_the_pass_band_to_the_stop() {
    let band = AxisBand {
        pass: 100.0,
        stop: 150.0,
    };
    assert_eq!(band.weight(-100.0), 1.0);
    assert!((band.weight(125.0) - 0.5).abs() < 1e-12);
    assert_eq!(band.weight(150.0), 0.0);
    assert_eq!(band.weight(-400.0), 0.0);
    let mut last = 1.0;
    for i in 0..=50 {
        let w = band.weight(100.0 + i as f64);
        assert!(w <= last, "monotone at {i}");
        last = w;
    }
}
