//! Imaging only some voxels of a grid: what the map's radar layer asks for near its surfaces.

mod common;

use common::*;
use fusemap_core::plugin::{RadarImager, VoxelGrid};
use fusemap_radar_imager::backprojection::BackProjection;
use fusemap_radar_imager::range::RangeOptions;
use fusemap_radar_imager::rma::Rma;
use fusemap_sim::radar::arrays::iwr6843isk_vertical;
use nalgebra::Point3;
use num_complex::Complex32;

/// A point target half a metre out, a 30 x 20 x 3 grid around it and every seventh voxel.
fn scene() -> (fusemap_core::radar::SarCapture, VoxelGrid, Vec<usize>) {
    let array = iwr6843isk_vertical();
    let cap = capture(
        &seed001_chirp(),
        &array,
        &rail(41, 0.002),
        &[(Point3::new(0.5, 0.04, 0.0), 1000.0)],
        &no_errors(&array),
        0.0,
        1,
    );
    let grid = VoxelGrid {
        origin: Point3::new(0.44, 0.0, -0.004),
        voxel: 0.004,
        dims: [30, 20, 3],
    };
    let voxels = (0..grid.voxel_count().unwrap()).step_by(7).collect();
    (cap, grid, voxels)
}

/// The listed voxels hold what the whole image holds there (back projection forms them on
/// their own, the range migration through the trait's default), every other voxel is
/// zero, and an index past the grid is an error naming it. Back projection sums the same
/// channels in the same order either way; its tolerance is f32 rounding, 1e-5 of the peak.
#[test]
fn listed_voxels_match_the_whole_image() {
    let (cap, grid, voxels) = scene();
    let imagers: [(&str, Box<dyn RadarImager>); 2] = [
        ("backprojection", Box::new(BackProjection::default())),
        (
            "rma",
            Box::new(Rma {
                range: RangeOptions::default(),
                full_band: false,
            }),
        ),
    ];
    for (name, imager) in imagers {
        let whole = imager.image(&cap, &grid).unwrap();
        let part = imager.image_voxels(&cap, &grid, &voxels).unwrap();
        let peak = whole.magnitudes().into_iter().fold(0.0f32, f32::max);
        assert!(peak > 0.0, "{name}: the target images");
        for (i, (w, p)) in whole.data().iter().zip(part.data()).enumerate() {
            let want = if i % 7 == 0 {
                *w
            } else {
                Complex32::new(0.0, 0.0)
            };
            assert!(
                (p - want).norm() <= 1e-5 * peak,
                "{name} voxel {i}: {p} vs {want}"
            );
        }
        let err = imager
            .image_voxels(&cap, &grid, &[3, 1800])
            .unwrap_err()
            .to_string();
        assert!(err.contains("voxel 1800"), "{name}: {err}");
    }
}
