//! rma forms only the aperture wavenumbers that reach the grid; the image within the grid is
//! the full-band one.

mod common;

use common::*;
use fusemap_core::plugin::{RadarImager, VoxelGrid};
use fusemap_radar_imager::rma::Rma;
use fusemap_sim::radar::arrays::iwr6843isk_vertical;
use nalgebra::Point3;

/// Seed 001's vertical array on a rail, with targets inside flat grids and far above, below
/// and beside them (whose arcs cross the grids at steep angles, the part of the spectrum the
/// band leaves out): on a 5 mm grid 8 cm tall and a 2 mm grid 6 cm tall, the band-limited
/// image differs from the full-band one by under 0.2 % RMS and under 0.1 % of the peak's
/// magnitude at any voxel (0.03-0.09 % RMS and 0.01-0.03 % measured; the taper's kernel,
/// three lengths from the widened grid's edge, bounds the leak to about a thousandth).
#[test]
fn the_grid_band_leaves_the_image_in_the_grid_unchanged() {
    let array = iwr6843isk_vertical();
    let targets = [
        (0.75, 0.32, 0.0),
        (0.6, 0.15, 0.02),
        (0.9, 0.25, -0.02),
        (0.8, 0.3, 0.3),
        (1.1, 0.2, -0.5),
        (0.7, 0.1, 0.08),
    ]
    .map(|(x, y, z)| (Point3::new(x, y, z), 1000.0));
    let cap = capture(
        &seed001_chirp(),
        &array,
        &rail(161, 0.002),
        &targets,
        &no_errors(&array),
        1.0,
        1,
    );
    let grids = [
        VoxelGrid {
            origin: Point3::new(0.5, -0.05, -0.04),
            voxel: 0.005,
            dims: [101, 91, 17],
        },
        VoxelGrid {
            origin: Point3::new(0.55, 0.1, -0.03),
            voxel: 0.002,
            dims: [101, 61, 31],
        },
    ];
    for grid in grids {
        let banded = Rma::default().image(&cap, &grid).unwrap();
        let full = Rma {
            full_band: true,
            ..Default::default()
        }
        .image(&cap, &grid)
        .unwrap();
        let peak = full.data().iter().map(|v| v.norm()).fold(0.0, f32::max);
        let (mut diff, mut power, mut worst) = (0.0f64, 0.0f64, 0.0f32);
        for (b, f) in banded.data().iter().zip(full.data()) {
            diff += f64::from((b - f).norm_sqr());
            power += f64::from(f.norm_sqr());
            worst = worst.max((b.norm() - f.norm()).abs() / peak);
        }
        let rms = (diff / power).sqrt();
        println!(
            "{} mm grid: {rms:.5} RMS, {worst:.5} of the peak",
            grid.voxel * 1e3
        );
        assert!(peak > 0.0 && rms < 2e-3, "{grid:?}: {rms} RMS");
        assert!(worst < 1e-3, "{grid:?}: {worst} of the peak");
    }
}
