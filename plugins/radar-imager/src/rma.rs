//! Near-field range migration (the wavenumber-domain algorithm of seed 001 section 4.2.3,
//! eq 4.31) for linear and planar monostatic apertures.
//!
//! With the aperture in the plane `x = 0` and the data conjugated to the form
//! `s(y', z', k) = sum p exp(-j 2 k R)`, the spatial FFT over the aperture gives `S(k_y, k_z, k)`,
//! and the dispersion relation of the round trip, `k_x = sqrt(4 k^2 - k_y^2 - k_z^2)`, maps each
//! wavenumber column onto a uniform `k_x` grid (the Stolt mapping, here by Keys cubic
//! interpolation along `k` after demodulating to the scene centre `X_c`, so the column varies
//! slowly, weighted by the Jacobian `dk / dk_x`). Components with `4 k^2 < k_y^2 + k_z^2` are
//! evanescent and dropped. A short aperture's point response is an arc whose spectrum fills the
//! visible band, but the grid holds only part of each arc: along each aperture axis only the
//! wavenumbers that reach the grid are formed (`grid_band.rs`; `full_band` forms them all).
//! The inverse 3D FFT is the reflectivity.
//!
//! The FFT period along each aperture axis holds the grid, the aperture and the reach of the
//! response's sidelobes ([`sidelobe_reach`]), so they do not wrap onto the image; the wavenumber
//! lines, gated to the grid's distances and demodulated, keep every [`line_step`]-th sample.
//!
//! The work is arranged so nothing of the size of the full `(k_y, k_z, k_x)` spectrum is held:
//! the y transform runs first on the small aperture array; then, per `k_y` in parallel
//! (`stolt.rs`), the z transform of that slab, the Stolt mapping of each of its columns, and
//! the inverse z transform evaluated directly at the grid's heights (a sum over `k_z`, cheaper
//! than an inverse FFT over the fine `k_z` sampling a short aperture's wide lobe needs).
//! Inverse FFTs along y and x (kept only over the distances the grid reads) finish the image,
//! which is resampled onto the requested grid (magnitude trilinear from four samples per voxel
//! in x, phase interpolated along x with the native carrier removed), so every imager's
//! volume shares one grid. A linear aperture (one axis of length one) gives a cylindrically
//! symmetric image: a voxel takes the value at its distance from the aperture line.

use crate::axis_fft::{AxisTransform, inverse_first_and_last, signed, transform_axis};
use crate::cpu::Build;
use crate::fastmath::{sincos_turns, wrap_turns};
use crate::grid_band::AxisBand;
use crate::interp::trilinear;
use crate::monostatic::{MonostaticGrid, to_monostatic};
use crate::params::flag;
use crate::range::{RangeOptions, sample_frequency_hz};
use crate::stolt::Stolt;
use fusemap_core::plugin::{RadarImager, RadarVolume, VoxelGrid};
use fusemap_core::radar::{ChirpConfig, SPEED_OF_LIGHT, SarCapture};
use fusemap_core::{CoreError, Result};
use num_complex::Complex32;
use rayon::prelude::*;
use rustfft::FftPlanner;

/// The `rma` imager.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Rma {
    /// Window along fast time (wavenumber) and DC removal; `upsample` is not used.
    pub range: RangeOptions,
    /// Form the whole visible band along the aperture axes instead of the part that reaches
    /// the grid (see `grid_band.rs`): the same image within the grid to about 0.1 %, at
    /// several times the cost for a short aperture.
    pub full_band: bool,
}

impl Rma {
    /// Parameters: `window`, `remove_dc`, `full_band`.
    pub fn from_params(t: &toml::Table) -> Result<Self> {
        Ok(Rma {
            range: RangeOptions::from_params(t)?,
            full_band: flag(t, "full_band")?.unwrap_or(false),
        })
    }
}

/// The wavenumber `k_n = 2 pi f_n / c` of ADC sample `n`.
fn wavenumber(chirp: &ChirpConfig, n: f64) -> f64 {
    std::f64::consts::TAU * sample_frequency_hz(chirp, n) / SPEED_OF_LIGHT
}

/// Window, DC removal, range gating to `[r0, r1]` metres from the aperture, conjugation and
/// demodulation to `xc` of every node's fast-time samples, of which every `step`-th is kept.
fn prepare(
    g: &mut MonostaticGrid,
    chirp: &ChirpConfig,
    opts: &RangeOptions,
    (r0, r1, xc): (f64, f64, f64),
    step: usize,
) {
    let n = g.samples;
    let w = opts.window.coefficients(n);
    let mut planner = FftPlanner::new();
    let (fwd, inv) = (planner.plan_fft_forward(n), planner.plan_fft_inverse(n));
    let bin_metres =
        SPEED_OF_LIGHT * chirp.sample_rate_hz / (2.0 * chirp.slope_hz_per_s * n as f64);
    let demod: Vec<Complex32> = (0..n)
        .map(|i| {
            let p = 2.0 * wavenumber(chirp, i as f64) * xc;
            Complex32::from_polar(1.0, p.rem_euclid(std::f64::consts::TAU) as f32)
        })
        .collect();
    g.data.par_chunks_mut(n).for_each(|s| {
        if opts.remove_dc {
            let mean = s.iter().sum::<Complex32>() / n as f32;
            s.iter_mut().for_each(|v| *v -= mean);
        }
        fwd.process(s);
        for (b, v) in s.iter_mut().enumerate() {
            let r = b as f64 * bin_metres;
            if r < r0 || r > r1 {
                *v = Complex32::new(0.0, 0.0);
            }
        }
        inv.process(s);
        for ((v, wi), d) in s.iter_mut().zip(&w).zip(&demod) {
            *v = v.conj() * *wi * d;
        }
    });
    if step > 1 {
        g.data = g
            .data
            .chunks_exact(n)
            .flat_map(|s| s.iter().step_by(step))
            .copied()
            .collect();
        g.samples = n.div_ceil(step);
    }
}

/// The largest phase step, radians per kept sample, of a gated and demodulated wavenumber line:
/// Keys cubic interpolation of a tone that turns this fast errs by at most 0.4 %.
pub const MAX_LINE_STEP: f64 = 0.6;

/// How many wavenumber samples to step between kept ones. Gated to `[r0, r1]` and demodulated
/// to their centre, the lines turn by at most `2 dk (r1 - r0) / 2` radians per sample, far
/// less than the sweep's sampling allows (its unambiguous range is metres, the gate often
/// less than one): keeping every `step`-th sample with that turn under [`MAX_LINE_STEP`] cuts
/// the z transform and the Stolt mapping's reads by `step`, and leaves at least four samples
/// for the cubic interpolation.
pub fn line_step(samples: usize, dk: f64, half_gate: f64) -> usize {
    let step = (MAX_LINE_STEP / (2.0 * half_gate * dk.abs()).max(1e-12)).floor() as usize;
    step.clamp(1, (samples.saturating_sub(1) / 3).max(1))
}

/// The smallest `2^a 3^b 5^c` at least `n`: a length rustfft transforms about as fast as a
/// power of two, often much shorter than the next one.
fn smooth_size(n: usize) -> usize {
    (n.max(1)..)
        .find(|&m| {
            let mut r = m;
            for p in [2, 3, 5] {
                while r % p == 0 {
                    r /= p;
                }
            }
            r == 1
        })
        .unwrap_or(n)
}

/// FFT length and kept spectrum length along one aperture axis: the FFT covers the aperture and
/// the image extent `span` without wrap-around; the spectrum keeps every wavenumber that
/// reaches the grid, `|k_axis| <= band.stop` (at most the propagating `2 k_max`: a short
/// aperture's point response is a curved arc whose spectrum fills the visible band, but only
/// the part of the arc inside the grid is imaged), zero-padded further where the grid's `step`
/// is finer.
fn axis_sizes(count: usize, spacing: f64, span: f64, step: f64, band: &AxisBand) -> (usize, usize) {
    if count == 1 {
        return (1, 1);
    }
    let plan = smooth_size(count + (span / spacing).ceil() as usize);
    let visible = 2 * (band.stop * plan as f64 * spacing / std::f64::consts::TAU) as usize + 2;
    let sampled = (plan as f64 * spacing / step).ceil() as usize;
    let keep = smooth_size(visible.min(plan).max(sampled)).clamp(2, 1 << 14);
    (plan, keep)
}

/// The carrier along x of the native image: k_x sample `m` sits at FFT index `m - band / 2`,
/// so the response of a scatterer ahead (`k_x` about twice the sweep's centre wavenumber)
/// turns by `turns_per_sample` from one native sample to the next. That indexing takes
/// `reference` turns per sample (the band's centre `k_x`) off the physical image's phase
/// `sum_m S_m exp(j k_x,m (d - r0))`, which [`Carrier::phase`] puts back, so a voxel's phase
/// does not depend on the band the grid asked for.
struct Carrier {
    turns_per_sample: f64,
    reference: f64,
}

impl Carrier {
    /// The phase at fractional native index `fx` of a line (`line(i)` the sample `first + i`
    /// of `kept`): the carrier removed from the two samples around it, the remaining slow
    /// phase interpolated linearly (unwrapped), the physical carrier put back. The nearest sample's
    /// phase alone errs by up to half the carrier's turn per sample (up to 0.7 rad at 5 mm
    /// voxels, 0.3 rad in the phase test).
    fn phase(&self, line: impl Fn(usize) -> Complex32, fx: f64, first: usize, kept: usize) -> f32 {
        let local = (fx - first as f64).clamp(0.0, (kept - 1) as f64);
        let lo = local.floor() as usize;
        let hi = (lo + 1).min(kept - 1);
        // In turns, wrapped by rounding (no libm remainder).
        let carrier = |i: f64| self.turns_per_sample * (first as f64 + i);
        let slow = |i: usize| {
            f64::from(line(i).arg()) / std::f64::consts::TAU - wrap_turns(carrier(i as f64))
        };
        let step = wrap_turns(slow(hi) - slow(lo));
        let physical =
            wrap_turns(carrier(local)) + wrap_turns(self.reference * (first as f64 + local));
        let turns = slow(lo) + (local - lo as f64) * step + physical;
        (std::f64::consts::TAU * wrap_turns(turns)) as f32
    }
}

/// Sidelobe level, relative to the peak, below which the response may wrap around the FFT period.
const WRAP_FLOOR: f64 = 0.01;

/// How far along one aperture axis (`count` nodes `spacing` apart) a point response at up to
/// `r1` metres keeps sidelobes above [`WRAP_FLOOR`]. On the arc of radius `R` the response at
/// offset `R sin(theta)` is weighted by the array factor, whose envelope is
/// `1 / (N |sin(k d sin(theta))|)` (round-trip phase `2 k d sin(theta)` per node) for every
/// wavenumber `k` of the sweep. That falls under the floor for `sin(theta) >= asin(1 / (N floor)) / (k0 d)`
/// unless a grating lobe (`k d sin(theta)` reaching `pi`) or a short aperture keeps it high to
/// endfire: then the whole arc, `r1`, must fit in the period. A short aperture's wide lobe and
/// its sidelobes wrapped by a shorter period leave a ripple across the image: at 1.2 m, the
/// 8.75 mm vertical aperture of seed 001 rippled 2 % with a period of about 10 mm.
fn sidelobe_reach(count: usize, spacing: f64, k0: f64, k_last: f64, r1: f64) -> f64 {
    if count <= 1 {
        return 0.0;
    }
    let edge = (1.0 / (count as f64 * WRAP_FLOOR)).min(1.0).asin();
    let (k_lo, k_hi) = (k0.min(k_last), k0.max(k_last));
    if k_hi * spacing >= std::f64::consts::PI - edge {
        return r1;
    }
    r1 * (edge / (k_lo * spacing)).min(1.0)
}

impl RadarImager for Rma {
    fn image(&self, capture: &SarCapture, grid: &VoxelGrid) -> Result<RadarVolume> {
        let count = grid
            .voxel_count()
            .filter(|&n| n > 0)
            .ok_or_else(|| CoreError::invalid("voxel grid", "empty or overflowing"))?;
        let chirp = capture.chirp;
        let extent = |a: usize| grid.dims[a].saturating_sub(1) as f64 * grid.voxel;
        let x_lo = grid.origin.x;
        let x_hi = x_lo + extent(0);
        let reference = 0.5 * (x_lo + x_hi);
        let mut g = to_monostatic(capture, reference.max(0.05))?;
        if g.ny == 1 && g.nz == 1 {
            return Err(CoreError::invalid(
                "SAR capture",
                "the aperture has no extent (one monostatic position): use range-azimuth",
            ));
        }
        // Distances from the aperture plane; a linear aperture images distance from its line.
        let (x0, x1) = (x_lo - g.plane_x, x_hi - g.plane_x);
        let lateral = |a: usize, c: f64, single: bool| {
            let lo = if a == 1 { grid.origin.y } else { grid.origin.z };
            if single {
                (lo - c).abs().max((lo + extent(a) - c).abs())
            } else {
                0.0
            }
        };
        let rho_max = x1
            .abs()
            .hypot(lateral(2, g.z0, g.nz == 1))
            .max(x1.abs().hypot(lateral(1, g.y0, g.ny == 1)));
        let margin = 5.0 * chirp.range_resolution_m();
        let (r0, r1) = ((x0 - margin).max(0.0), rho_max + margin);
        let xc = 0.5 * (r0 + r1);
        let k0 = wavenumber(&chirp, 0.0);
        let step = line_step(g.samples, wavenumber(&chirp, 1.0) - k0, 0.5 * (r1 - r0));
        prepare(&mut g, &chirp, &self.range, (r0, r1, xc), step);
        let n = g.samples;
        // Native sampling across: the voxel, or finer where zero padding is asked for.
        let ap_y = (g.ny - 1) as f64 * g.dy;
        let ap_z = (g.nz - 1) as f64 * g.dz;
        let dk = wavenumber(&chirp, step as f64) - k0;
        let k_last = k0 + dk * (n - 1) as f64;
        // The FFT period must hold the grid, the aperture and the reach of the point response's
        // sidelobes, or they wrap onto the image.
        let reach = |count: usize, spacing: f64| sidelobe_reach(count, spacing, k0, k_last, r1);
        // Only the wavenumbers along each axis that reach the grid are formed.
        let band = |a: usize, first: f64, length: f64| {
            let lo = if a == 1 { grid.origin.y } else { grid.origin.z };
            let voxels = (lo, lo + extent(a));
            if self.full_band {
                AxisBand::visible(k_last)
            } else {
                AxisBand::new(voxels, (first, first + length), x0, k_last)
            }
        };
        let (y_band, z_band) = (band(1, g.y0, ap_y), band(2, g.z0, ap_z));
        let (py, ky) = axis_sizes(
            g.ny,
            g.dy,
            extent(1) + ap_y + reach(g.ny, g.dy),
            grid.voxel,
            &y_band,
        );
        let (pz, kz) = axis_sizes(
            g.nz,
            g.dz,
            extent(2) + ap_z + reach(g.nz, g.dz),
            grid.voxel,
            &z_band,
        );
        // The y transform first, on the small [ny][nz][n] array: [Ky][nz][n], tapered to the
        // band.
        let (mut d, _) = transform_axis(&g.data, [g.ny, g.nz, n], 0, py, ky);
        // Stolt mapping onto a uniform kx grid spanning the gated range extent.
        let kyv =
            |q: usize| std::f64::consts::TAU * signed(q, ky) as f64 / (py as f64 * g.dy.max(1e-9));
        let kzv =
            |q: usize| std::f64::consts::TAU * signed(q, kz) as f64 / (pz as f64 * g.dz.max(1e-9));
        // (A single node along an axis has the one wavenumber 0, whose weight is 1.)
        for (qy, slab) in d.chunks_mut(g.nz * n).enumerate() {
            let w = y_band.weight(kyv(qy)) as f32;
            if w < 1.0 {
                slab.iter_mut().for_each(|v| *v *= w);
            }
        }
        let kappa_max = (0..ky)
            .map(kyv)
            .fold(0.0, |a: f64, v| a.max(v.abs()))
            .hypot((0..kz).map(kzv).fold(0.0, |a: f64, v| a.max(v.abs())));
        let kx_min = (4.0 * k0 * k0 - kappa_max * kappa_max).max(0.0).sqrt();
        let kx_max = 2.0 * k_last;
        let length = (r1 - r0) * 1.25;
        let dkx = std::f64::consts::TAU / length;
        let band = ((kx_max - kx_min) / dkx).ceil() as usize + 1;
        // Four native samples per voxel along x, and at least one per k_x sample (the
        // image's Nyquist rate): magnitudes are looked up linearly, whose error at the range
        // lobe's top grows as the square of the spacing, so four samples per voxel cut it
        // sixteenfold against the voxel's own (0.05 % at seed 001's 5 mm voxels).
        let nx = smooth_size(band.max(4 * (length / grid.voxel).ceil() as usize));
        // Heights to image: each z slice of the grid, or for a linear aperture along y (which
        // images distance from its line) the one native slice.
        let zs: Vec<f64> = if g.nz == 1 {
            vec![g.z0]
        } else {
            (0..grid.dims[2])
                .map(|k| grid.origin.z + k as f64 * grid.voxel)
                .collect()
        };
        let nzq = zs.len();
        // Only the distances the grid reads (from its nearest plane to its farthest corner,
        // with the lookups' margin) are kept along x, so the y transform runs only there.
        let dx = length / nx as f64;
        let index = |d: f64| (d - r0) / dx;
        let first = (index(x0.max(0.0)).floor() - 1.0).clamp(0.0, nx as f64) as usize;
        let end = (index(rho_max).ceil() + 2.0).clamp(first as f64, nx as f64) as usize;
        if ky.saturating_mul(nzq).saturating_mul(band.max(end - first)) > 1 << 28 {
            return Err(CoreError::invalid(
                "voxel grid",
                format!(
                    "range migration would need a {ky} x {nzq} x {} spectrum; coarsen the voxel or shrink the grid",
                    band.max(end - first)
                ),
            ));
        }
        // Per k_y (in parallel): the z transform of its [nz][n] slab to [Kz][n], the Stolt
        // mapping of each (k_y, k_z) column onto the k_x grid, and the sum over k_z straight
        // into the requested heights (the inverse z transform evaluated only where the grid
        // needs it): spec[qy][zq][m] = sum_qz Stolt(S)(k_y, k_z, k_x,m) exp(j k_z (z_q - z0)).
        // The inverse z transform's weights exp(j k_z (z - z0)), [k_z][height], tapered to the
        // band.
        let steering: Vec<Complex32> = (0..kz)
            .flat_map(|qz| zs.iter().map(move |&z| (qz, z)))
            .map(|(qz, z)| {
                let turns = wrap_turns(kzv(qz) * (z - g.z0) / std::f64::consts::TAU);
                let (sin, cos) = sincos_turns(turns as f32);
                let w = z_band.weight(kzv(qz)) as f32;
                Complex32::new(cos * w, sin * w)
            })
            .collect();
        let z_transform = AxisTransform::new(g.nz, pz, kz);
        let stolt = Stolt {
            data: &d,
            samples: n,
            ky: (0..ky).map(kyv).collect(),
            kz: (0..kz).map(kzv).collect(),
            k0,
            dk,
            k_last,
            kx_min,
            dkx,
            band,
            r0,
            xc,
            steering,
            heights: nzq,
            z_transform: &z_transform,
        };
        let spec = stolt.spectrum(Build::detect());
        // Inverse FFTs along y and x. Native sample (j, zq, i) is at y0 + j Dy (periodic),
        // height zs[zq] and distance r0 + (first + i) dx from the aperture.
        let native = inverse_first_and_last(spec, [ky, nzq, band], nx, first..end);
        let kept = end - first;
        let dy_n = py as f64 * g.dy / ky as f64;
        // The native volume is [j][zq][i] (x fastest, then height, then y): looked up as dims
        // [kept, nzq, ky] with fractional indices (x, height slice, y).
        let ndims = [kept, nzq, ky];
        let carrier = Carrier {
            turns_per_sample: ((k0 + k_last - kx_min) / dkx - (band / 2) as f64) / nx as f64,
            reference: (kx_min / dkx + (band / 2) as f64) / nx as f64,
        };
        let [gx, gy, _] = grid.dims;
        let mut data = vec![Complex32::new(0.0, 0.0); count];
        data.par_chunks_mut(gx).enumerate().for_each(|(col, out)| {
            let (jy, kz_i) = (col % gy, col / gy);
            let y = grid.origin.y + jy as f64 * grid.voxel;
            let z = grid.origin.z + kz_i as f64 * grid.voxel;
            for (i, o) in out.iter_mut().enumerate() {
                let x = grid.origin.x + i as f64 * grid.voxel - g.plane_x;
                let mut dist = x;
                if g.nz == 1 {
                    dist = x.hypot(z - g.z0);
                }
                if g.ny == 1 {
                    dist = x.hypot(y - g.y0);
                }
                let fy = if g.ny == 1 { 0.0 } else { (y - g.y0) / dy_n };
                let fz = if g.nz == 1 { 0.0 } else { kz_i as f64 };
                let fx = index(dist);
                let f = [fx - first as f64, fz, fy];
                if fx < -0.5 || fx > nx as f64 - 0.5 || native.is_empty() {
                    continue;
                }
                let m = trilinear(|i| native[i].norm(), ndims, f, [false, false, true]);
                let near =
                    |a: usize, v: f64| (v.round() as isize).rem_euclid(ndims[a] as isize) as usize;
                let (nk, nj) = (near(1, f[1]), near(2, f[2]));
                let line = |i: usize| native[(nj * nzq + nk) * kept + i];
                *o = Complex32::from_polar(m, carrier.phase(line, fx, first, kept));
            }
        });
        RadarVolume::new(*grid, data)
    }
}
