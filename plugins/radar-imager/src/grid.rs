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
