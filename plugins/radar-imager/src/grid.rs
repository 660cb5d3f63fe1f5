//! The default voxel grid every imager of a capture shares, so volumes compare voxel by voxel.

use fusemap_core::plugin::VoxelGrid;
use fusemap_core::radar::SarCapture;
use nalgebra::Point3;

/// Most voxels a default grid holds; the voxel grows until the grid fits.
pub const MAX_DEFAULT_VOXELS: usize = 4_000_000;

/// A grid in front of the aperture: x from 0.3 m to the chirp's unambiguous range (at most
/// 5 m); across each axis along which the virtual aperture extends, +-0.6 of that depth beyond
/// the aperture, and one slice at the aperture's height otherwise; voxel half the range
/// resolution (at least 5 mm), enlarged until the grid holds at most [`MAX_DEFAULT_VOXELS`].
pub fn default_grid(capture: &SarCapture) -> VoxelGrid {
    let channels = capture.array.virtual_channels();
    let virt: Vec<Point3<f64>> = capture
        .aperture
        .positions
        .iter()
        .flat_map(|p| channels.iter().map(move |v| p + v.coords))
        .collect();
    let (mut lo, mut hi) = (
        Point3::new(f64::MAX, f64::MAX, f64::MAX),
        Point3::new(f64::MIN, f64::MIN, f64::MIN),
    );
    for v in &virt {
        lo = lo.inf(v);
        hi = hi.sup(v);
    }
    if virt.is_empty() {
        (lo, hi) = (Point3::origin(), Point3::origin());
    }
    let lambda = capture.chirp.centre_wavelength_m();
    let depth = capture.chirp.max_range_m().min(5.0);
    let (x0, x1) = (0.3, depth.max(0.6));
    let mut voxel = (capture.chirp.range_resolution_m() / 2.0).max(0.005);
    let span = |a: usize| {
        let (l, h) = (lo[a], hi[a]);
        if h - l > lambda {
            (l - 0.6 * x1, h + 0.6 * x1)
        } else {
            let c = 0.5 * (l + h);
            (c, c)
        }
    };
    let (ys, zs) = (span(1), span(2));
    loop {
        let n = |(a, b): (f64, f64)| ((b - a) / voxel).floor() as usize + 1;
        let dims = [n((x0, x1)), n(ys), n(zs)];
        if dims.iter().product::<usize>() <= MAX_DEFAULT_VOXELS {
            return VoxelGrid {
                origin: Point3::new(x0, ys.0, zs.0),
                voxel,
                dims,
            };
        }
        voxel *= 1.25;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fusemap_core::radar::{Aperture, CubeLayout, RadarCube};
    use num_complex::Complex32;

    fn capture(array: fusemap_core::radar::ArrayGeometry, positions: usize) -> SarCapture {
        let chirp = crate::range::tests::chirp();
        let (tx, rx) = (array.tx.len(), array.rx.len());
        let layout = CubeLayout::Scan {
            positions,
            tx,
            rx,
            samples: 256,
        };
        SarCapture {
            chirp,
            array,
            aperture: Aperture {
                positions: (0..positions)
                    .map(|k| Point3::new(0.0, 0.002 * k as f64, 0.0))
                    .collect(),
            },
            cube: RadarCube::new(
                layout,
                vec![Complex32::new(0.0, 0.0); positions * tx * rx * 256],
            )
            .unwrap(),
        }
    }

    #[test]
    fn the_default_grid_spans_resolved_axes_and_fits_its_budget() {
        // Planar: a 0.4 m rail along y and the 8.5 mm vertical array.
        let planar = default_grid(&capture(
            fusemap_sim::radar::arrays::iwr6843isk_vertical(),
            200,
        ));
        let n = planar.voxel_count().unwrap();
        assert!(n <= MAX_DEFAULT_VOXELS && n > MAX_DEFAULT_VOXELS / 2, "{n}");
        assert!(planar.voxel >= 0.0188 / 2.0 - 1e-4, "{}", planar.voxel);
        assert_eq!(planar.origin.x, 0.3);
        let far = planar.origin.x + (planar.dims[0] - 1) as f64 * planar.voxel;
        assert!(far > 4.9 && far <= 5.0, "{far}");
        assert!(planar.origin.y < -2.9 && planar.dims[2] > 1);
        // Linear along y only (the azimuth array at one height): one z slice.
        let linear = default_grid(&capture(
            fusemap_sim::radar::arrays::iwr6843isk_azimuth(),
            50,
        ));
        assert_eq!(linear.dims[2], 1);
        assert!(
            (linear.origin.z + 0.00121).abs() < 1e-4,
            "{}",
            linear.origin.z
        );
    }
}
