//! Tests of `fusemap_radar_imager::aperture_taper` (src/aperture_taper.rs).

use fusemap_radar_imager::aperture_taper::*;
use fusemap_radar_imager::window::Window;
use nalgebra::{Point3, Vector3};

/// A tilted 11 x 5 grid: the weights follow the window along both of its axes (not the
/// frame's), peak in the middle, are symmetric, and average 1.
#[test]
fn weights_follow_the_window_along_the_aperture_axes() {
    let (u, v) = (
        Vector3::new(1.0, 1.0, 0.0).normalize(),
        Vector3::new(0.0, 0.0, 1.0),
    );
    let grid: Vec<Point3<f64>> = (0..5)
        .flat_map(|j| (0..11).map(move |i| (i, j)))
        .map(|(i, j)| Point3::from(u * (0.01 * i as f64) + v * (0.02 * j as f64)))
        .collect();
    let w = aperture_weights(&grid, Window::Hann);
    let at = |i: usize, j: usize| w[j * 11 + i];
    let mean = w.iter().sum::<f32>() / w.len() as f32;
    assert!((mean - 1.0).abs() < 1e-5, "{mean}");
    assert!(at(5, 2) > at(3, 2) && at(3, 2) > at(1, 2), "{w:?}");
    assert!(at(5, 2) > at(5, 1), "{w:?}");
    assert!((at(2, 1) - at(8, 3)).abs() < 1e-5, "{w:?}");
    // Hann is zero at the ends of each axis.
    assert!(at(0, 2).abs() < 1e-6 && at(5, 0).abs() < 1e-6, "{w:?}");
    // A line aperture is tapered along its one axis only; no window leaves all at 1.
    let line: Vec<Point3<f64>> = (0..9)
        .map(|i| Point3::new(0.0, 0.0, 0.005 * i as f64))
        .collect();
    let w = aperture_weights(&line, Window::Taylor);
    assert!(
        w[4] > w[0] && w[0] > 0.0 && (w[0] - w[8]).abs() < 1e-5,
        "{w:?}"
    );
    assert!(
        aperture_weights(&line, Window::None)
            .iter()
            .all(|&v| v == 1.0)
    );
    assert_eq!(aperture_weights(&line[..1], Window::Hann), vec![1.0]);
}
