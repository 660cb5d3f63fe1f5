//! The band of aperture wavenumbers a voxel grid can hold, so the range migration forms only
//! the part of the spectrum that reaches the image.
//!
//! Seen as back projection, a voxel sums `exp(j 2 k |v - n|)` over the aperture nodes `n` and
//! the sweep's wavenumbers `k`: near the voxel that is a plane wave of spatial frequency
//! `2 k (v - n) / |v - n|`. Along an aperture axis its component is `2 k u / sqrt(u^2 + x^2)`,
//! with `u` the voxel's offset from the node along the axis and `x` its distance in front of
//! the aperture. Over the grid and the aperture that is at most `2 k_max sin(theta_max)`, the
//! steepest line from a node to a voxel, and the image within the grid is band-limited to it:
//! the rest of the spectrum (`|k_axis|` up to `2 k_max`) holds the steep flanks of the point
//! responses' arcs, which lie outside the grid. A short vertical aperture in front of a flat
//! grid (seed 001's rail: 8.75 mm tall, a grid 8 cm tall at 0.5 m and more) needs about two
//! fifths of the visible band, taper included.
//!
//! Cutting the spectrum is a low-pass along the axis: the cut is a raised-cosine taper over a
//! further [`TAPER`] of the band, whose kernel has a length of about `2 pi / (stop - pass)` and
//! falls as the cube of the distance beyond it, and the grid is widened by [`KERNELS`] such
//! lengths before the steepest angle is taken, so the arcs' flanks outside the widened grid do
//! not ring into it.

/// The grid is widened on each side by this many lengths of the cut's kernel. Measured on seed
/// 001's rail (six targets, some far outside the grid), the band-limited image differs from
/// the full-band one by under 0.1 % RMS with three lengths; with half a length 1.1 %.
const KERNELS: f64 = 3.0;

/// The taper's width, as a share of the pass band.
const TAPER: f64 = 1.0;

/// The wavenumbers along one aperture axis that reach the grid: passed whole up to `pass`,
/// tapered to zero at `stop` (rad/m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisBand {
    pub pass: f64,
    pub stop: f64,
}

impl AxisBand {
    /// The band for voxels spanning `voxels` (metres along the axis, low to high), nodes
    /// spanning `nodes`, the nearest voxel `near` metres in front of the aperture, and the
    /// sweep's largest wavenumber `k_max` (rad/m). A grid that reaches the aperture plane
    /// holds every angle, so the band is the whole visible one, `2 k_max`.
    pub fn new(voxels: (f64, f64), nodes: (f64, f64), near: f64, k_max: f64) -> Self {
        let visible = 2.0 * k_max;
        if near <= 0.0 {
            return AxisBand::visible(k_max);
        }
        // The sine of the steepest line from a node to the grid widened by `m`.
        let base = (voxels.1 - nodes.0).abs().max((nodes.1 - voxels.0).abs());
        let sine = |m: f64| (base + m) / (base + m).hypot(near);
        let kernel = |m: f64| std::f64::consts::TAU / (TAPER * visible * sine(m));
        // The margin holding `KERNELS` lengths of the kernel it leads to: `m - KERNELS
        // kernel(m)` rises with `m`, below zero at 0 and not below it at `hi` (where the
        // sine is at least 1 / sqrt(2)), so bisection finds its root.
        let (mut lo, mut hi) = (0.0, near.max(KERNELS * kernel(near)));
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if mid < KERNELS * kernel(mid) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let pass = visible * sine(hi);
        AxisBand {
            pass,
            stop: (pass * (1.0 + TAPER)).min(visible),
        }
    }

    /// Every propagating wavenumber, `|k_axis| <= 2 k_max`, untapered.
    pub fn visible(k_max: f64) -> Self {
        AxisBand {
            pass: 2.0 * k_max,
            stop: 2.0 * k_max,
        }
    }

    /// The weight of wavenumber `k`: 1 in the pass band, a raised cosine down to 0 at `stop`.
    pub fn weight(&self, k: f64) -> f64 {
        let k = k.abs();
        if k <= self.pass {
            1.0
        } else if k >= self.stop {
            0.0
        } else {
            0.5 * (1.0 + (std::f64::consts::PI * (k - self.pass) / (self.stop - self.pass)).cos())
        }
    }
}
