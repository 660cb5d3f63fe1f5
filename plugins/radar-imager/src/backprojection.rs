//! Time-domain back projection (delay and sum), FUSEN's imager (seed 002 section 4.1).
//!
//! Every voxel `p` sums, over all scan positions and TX-RX pairs, the range profile at the exact
//! bistatic path `R = |p - TX| + |RX - p|`, linearly interpolated in the zero-padded profile, with
//! the matched phase `exp(-j 2 pi (f0 tau + S tau t_c - S tau^2 / 2))` removed and, optionally,
//! the spreading loss undone by the weight `|p - TX| |RX - p|`:
//! `I(p) = sum_c w_c(p) X_c(R_c(p) / dR) exp(-j phi(R_c(p)))`.
//! Works for any aperture, irregular ones included. The weight `w_c` gathers:
//! - the equalisation of overlapping virtual channels (`equalise_channels`, on by default,
//!   [`crate::channel_equalisation`]): `1 / W` for the `W` pairs sharing a virtual place;
//! - an optional taper across the aperture (`aperture_window`, [`crate::aperture_taper`]) by
//!   the virtual element's place in it, to lower the image's sidelobes;
//! - the spreading loss undone, `R_tx R_rx` (`compensate_spreading`);
//! - the element pattern undone (`element_pattern = q`, 0 by default: isotropic elements):
//!   each patch's one-way amplitude gain is modelled `cos(theta)^q`, `theta` the angle between
//!   boresight (+x) and the voxel, so `w_c` is divided by `(cos theta_tx cos theta_rx)^q`,
//!   `cos theta = (p - A).x / |p - A|`, with the boost held to 20 dB (`cos` products below
//!   `10^(-1/q)` count as that) so that voxels far off boresight or behind the array do not
//!   amplify noise without bound.
//!
//! Voxel columns along x run in parallel (rayon); for each channel, a first pass computes
//! paths, bins and phases for the whole column in a form the compiler vectorises, a second
//! gathers and accumulates.

use crate::aperture_taper::aperture_weights;
use crate::channel_equalisation::equalisation_weights;
use crate::cpu::Build;
use crate::fastmath::sincos_turns;
use crate::params::{flag, number, window};
use crate::range::{RangeCompressor, RangeOptions, sample_at};
use crate::window::Window;
use fusemap_core::plugin::{RadarImager, RadarVolume, VoxelGrid};
use fusemap_core::radar::SarCapture;
use fusemap_core::{CoreError, Result};
use nalgebra::Point3;
use num_complex::Complex32;
use rayon::prelude::*;

/// The `backprojection` imager.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BackProjection {
    pub range: RangeOptions,
    /// Multiply each contribution by `R_tx R_rx` (undo the `1 / (R_tx R_rx)` spreading).
    pub compensate_spreading: bool,
    /// Taper across the aperture (none: every contribution weighs 1).
    pub aperture_window: Window,
    /// Divide each pair by the number of pairs at its virtual place (seed 002 section 4.1).
    pub equalise_channels: bool,
    /// Exponent `q` of the element pattern `cos(theta)^q` to undo (0: isotropic, nothing
    /// undone).
    pub element_pattern: f64,
}

impl Default for BackProjection {
    fn default() -> Self {
        BackProjection {
            range: RangeOptions::default(),
            compensate_spreading: true,
            aperture_window: Window::None,
            equalise_channels: true,
            element_pattern: 0.0,
        }
    }
}

/// The most the element-pattern compensation multiplies a contribution by (20 dB).
const MAX_PATTERN_GAIN: f64 = 10.0;

impl BackProjection {
    /// Parameters: the [`RangeOptions`] keys, `compensate_spreading` (bool),
    /// `aperture_window` (`none`, `hann` or `taylor`), `equalise_channels` (bool) and
    /// `element_pattern` (the exponent `q`, 0 to 8).
    pub fn from_params(t: &toml::Table) -> Result<Self> {
        let mut b = BackProjection {
            range: RangeOptions::from_params(t)?,
            ..Default::default()
        };
        b.compensate_spreading = flag(t, "compensate_spreading")?.unwrap_or(b.compensate_spreading);
        b.aperture_window = window(t, "aperture_window")?.unwrap_or(b.aperture_window);
        b.equalise_channels = flag(t, "equalise_channels")?.unwrap_or(b.equalise_channels);
        if let Some(q) = number(t, "element_pattern").transpose()? {
            if !(0.0..=8.0).contains(&q) {
                return Err(CoreError::invalid(
                    "element_pattern",
                    format!("{q}: the exponent of cos(theta)^q must be in 0..=8"),
                ));
            }
            b.element_pattern = q;
        }
        Ok(b)
    }
}

/// One TX-RX pair at one scan position: antenna positions and its range profile.
pub struct Channel {
    /// The transmitter's position, m.
    pub tx: [f32; 3],
    /// The receiver's position, m.
    pub rx: [f32; 3],
    /// The range-compressed samples, weighted.
    pub profile: Vec<Complex32>,
}

/// Every (position, TX-RX pair) with its range profile, weighted by the aperture taper and,
/// with `equalise`, the equalisation of overlapping virtual places.
fn channels(
    capture: &SarCapture,
    rc: &RangeCompressor,
    window: Window,
    equalise: bool,
) -> Vec<Channel> {
    let a = &capture.array;
    let pairs = || {
        capture
            .aperture
            .positions
            .iter()
            .enumerate()
            .flat_map(|(k, pos)| {
                a.tx.iter().enumerate().flat_map(move |(t, tx)| {
                    a.rx.iter()
                        .enumerate()
                        .map(move |(r, rx)| (k, t, r, pos + tx.coords, pos + rx.coords))
                })
            })
    };
    let elements: Vec<Point3<f64>> = pairs()
        .map(|(.., tx, rx)| nalgebra::center(&tx, &rx))
        .collect();
    let mut weights = aperture_weights(&elements, window);
    if equalise {
        // Places closer than a fiftieth of a wavelength are one place.
        let tol = capture.chirp.centre_wavelength_m() / 50.0;
        for (w, e) in weights.iter_mut().zip(equalisation_weights(&elements, tol)) {
            *w *= e;
        }
    }
    pairs()
        .zip(weights)
        .map(|((k, t, r, tx, rx), w)| {
            let mut profile = vec![Complex32::new(0.0, 0.0); rc.bins()];
            if let Some(s) = capture.cube.scan_samples(k, t, r) {
                rc.compress(s, &mut profile);
            }
            if w != 1.0 {
                profile.iter_mut().for_each(|v| *v *= w);
            }
            let f = |p: Point3<f64>| [p.x as f32, p.y as f32, p.z as f32];
            Channel {
                tx: f(tx),
                rx: f(rx),
                profile,
            }
        })
        .collect()
}

/// The per-path constants: bins per metre of path, the matched phase `pa R - pb R^2` (turns),
/// whether the spreading `R_tx R_rx` is undone (1) or not (0), and the element pattern's
/// exponent `q` with the smallest cosine product it compensates.
#[derive(Debug, Clone, Copy)]
pub struct Focus {
    /// Profile bins per metre of path.
    pub bins_per_metre: f32,
    /// `pa` of the matched phase, turns per metre.
    pub pa: f32,
    /// `pb` of the matched phase, turns per square metre.
    pub pb: f32,
    /// 1 where the spreading is undone, 0 where not.
    pub spread: f32,
    /// The element pattern's exponent `q`.
    pub pattern: f32,
    /// The smallest cosine product the pattern compensates.
    pub min_cos: f32,
}

/// Per-thread buffers: the task's voxel centres, and each voxel's profile bin and matched
/// weight for the current channel.
pub struct Scratch {
    x: Vec<f32>,
    y: Vec<f32>,
    z: Vec<f32>,
    bin: Vec<f32>,
    wr: Vec<f32>,
    wi: Vec<f32>,
}

impl Scratch {
    /// Buffers for `n` voxels.
    pub fn new(n: usize) -> Self {
        let v = vec![0f32; n];
        Scratch {
            x: v.clone(),
            y: v.clone(),
            z: v.clone(),
            bin: v.clone(),
            wr: v.clone(),
            wi: v,
        }
    }

    /// The first `n` voxel centres, to fill.
    pub fn voxels(&mut self, n: usize) -> impl Iterator<Item = ((&mut f32, &mut f32), &mut f32)> {
        self.x[..n]
            .iter_mut()
            .zip(self.y[..n].iter_mut())
            .zip(self.z[..n].iter_mut())
    }
}

/// [`accumulate`] in each [`Build`]: portable (SSE2 on x86-64); AVX2 + FMA (eight lanes and
/// fused multiply-adds, and the second pass in intrinsics); AVX-512 (the first pass sixteen
/// lanes wide, the second pass in AVX-512 intrinsics).
impl Build {
    /// The pattern-free first pass stays as lean as before; the pattern's power is its own
    /// instance.
    pub fn accumulate(
        self,
        chans: &[Channel],
        focus: Focus,
        scratch: &mut Scratch,
        out: &mut [Complex32],
    ) {
        if focus.pattern == 0.0 {
            self.accumulate_with::<false>(chans, focus, scratch, out)
        } else {
            self.accumulate_with::<true>(chans, focus, scratch, out)
        }
    }

    fn accumulate_with<const PATTERN: bool>(
        self,
        chans: &[Channel],
        focus: Focus,
        scratch: &mut Scratch,
        out: &mut [Complex32],
    ) {
        match self {
            Build::Portable => {
                accumulate::<PATTERN>(chans, focus, scratch, out, add_samples_portable)
            }
            // SAFETY: `detect` found these features on this CPU.
            #[cfg(target_arch = "x86_64")]
            Build::Avx2 => unsafe { accumulate_avx2::<PATTERN>(chans, focus, scratch, out) },
            #[cfg(target_arch = "x86_64")]
            Build::Avx512 => unsafe { accumulate_avx512::<PATTERN>(chans, focus, scratch, out) },
        }
    }
}

/// [`accumulate`] compiled for AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn accumulate_avx2<const PATTERN: bool>(
    chans: &[Channel],
    focus: Focus,
    scratch: &mut Scratch,
    out: &mut [Complex32],
) {
    accumulate::<PATTERN>(chans, focus, scratch, out, add_samples_avx2)
}

/// [`accumulate`] compiled for AVX-512F (the first pass sixteen lanes wide), AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2,fma")]
fn accumulate_avx512<const PATTERN: bool>(
    chans: &[Channel],
    focus: Focus,
    scratch: &mut Scratch,
    out: &mut [Complex32],
) {
    accumulate::<PATTERN>(chans, focus, scratch, out, add_samples_avx512)
}

/// The second pass in AVX-512 intrinsics.
#[cfg(target_arch = "x86_64")]
fn add_samples_avx512(
    profile: &[Complex32],
    bin: &[f32],
    wr: &[f32],
    wi: &[f32],
    out: &mut [Complex32],
) {
    // SAFETY: only the AVX-512 build passes this, which runs where `Build::detect` found
    // AVX-512F, AVX2 and FMA.
    unsafe { crate::backprojection_x86::accumulate_512(profile, bin, wr, wi, out) }
}

/// The second pass in AVX2 intrinsics.
#[cfg(target_arch = "x86_64")]
fn add_samples_avx2(
    profile: &[Complex32],
    bin: &[f32],
    wr: &[f32],
    wi: &[f32],
    out: &mut [Complex32],
) {
    // SAFETY: only the AVX2 and AVX-512 builds pass this, which run where `Build::detect`
    // found AVX2 and FMA.
    unsafe { crate::backprojection_x86::accumulate(profile, bin, wr, wi, out) }
}

/// The second pass: `out[v] += sample_at(profile, bin[v]) * (wr[v] + j wi[v])`.
type AddSamples = fn(&[Complex32], &[f32], &[f32], &[f32], &mut [Complex32]);

/// Adds every channel's matched, interpolated profile sample to the task's voxels; with
/// `PATTERN`, each divided by the element pattern's two-way gain.
#[inline(always)]
fn accumulate<const PATTERN: bool>(
    chans: &[Channel],
    focus: Focus,
    scratch: &mut Scratch,
    out: &mut [Complex32],
    add_samples: AddSamples,
) {
    let n = out.len();
    let Scratch {
        x,
        y,
        z,
        bin,
        wr,
        wi,
    } = scratch;
    let (x, y, z) = (&x[..n], &y[..n], &z[..n]);
    let (bin, wr, wi) = (&mut bin[..n], &mut wr[..n], &mut wi[..n]);
    for ch in chans {
        // Zipped slices (no bounds checks) and a branch-free body: this pass vectorises.
        for (((((x, y), z), b), r), i) in x
            .iter()
            .zip(y)
            .zip(z)
            .zip(bin.iter_mut())
            .zip(wr.iter_mut())
            .zip(wi.iter_mut())
        {
            let (ax, ay, az) = (x - ch.tx[0], y - ch.tx[1], z - ch.tx[2]);
            let (bx, by, bz) = (x - ch.rx[0], y - ch.rx[1], z - ch.rx[2]);
            let rt = (ax * ax + ay * ay + az * az).sqrt();
            let rr = (bx * bx + by * by + bz * bz).sqrt();
            let path = rt + rr;
            *b = path * focus.bins_per_metre;
            let (s, cs) = sincos_turns(-(focus.pa * path - focus.pb * path * path));
            let mut w = 1.0 + focus.spread * (rt * rr - 1.0);
            if PATTERN {
                let cos = ((ax * bx) / (rt * rr)).max(focus.min_cos);
                w *= cos.powf(-focus.pattern);
            }
            *r = cs * w;
            *i = s * w;
        }
        add_samples(&ch.profile, bin, wr, wi, out);
    }
}

/// `out[v] += sample_at(profile, bin[v]) * (wr[v] + j wi[v])`: the portable loop, inlined into
/// each build of [`accumulate`].
#[inline(always)]
fn add_samples_portable(
    profile: &[Complex32],
    bin: &[f32],
    wr: &[f32],
    wi: &[f32],
    out: &mut [Complex32],
) {
    for (((o, b), r), i) in out.iter_mut().zip(bin).zip(wr).zip(wi) {
        *o += sample_at(profile, *b) * Complex32::new(*r, *i);
    }
}

impl BackProjection {
    /// The capture's taper-weighted channels and the path constants of its chirp.
    fn prepare(&self, capture: &SarCapture) -> Result<(Vec<Channel>, Focus)> {
        capture.validate()?;
        let rc = RangeCompressor::new(&capture.chirp, self.range)?;
        let chans = channels(capture, &rc, self.aperture_window, self.equalise_channels);
        let chirp = capture.chirp;
        let tc =
            chirp.adc_start_time_s + (chirp.samples as f64 - 1.0) / (2.0 * chirp.sample_rate_hz);
        let c = fusemap_core::radar::SPEED_OF_LIGHT;
        // phase(path) = pa path - pb path^2 turns; in f32 a 5 m path rounds to about 1e-4 turns
        // (0.04 degrees).
        let focus = Focus {
            bins_per_metre: (1.0 / rc.path_per_bin()) as f32,
            pa: ((chirp.start_frequency_hz + chirp.slope_hz_per_s * tc) / c) as f32,
            pb: (0.5 * chirp.slope_hz_per_s / (c * c)) as f32,
            spread: f32::from(u8::from(self.compensate_spreading)),
            pattern: self.element_pattern as f32,
            min_cos: MAX_PATTERN_GAIN.powf(-1.0 / self.element_pattern.max(1e-9)) as f32,
        };
        Ok((chans, focus))
    }
}

/// The image at `count` points, point `v` at `centre(v)`, in parallel tasks of `chunk` points.
fn back_project(
    chans: &[Channel],
    focus: Focus,
    count: usize,
    chunk: usize,
    centre: impl Fn(usize) -> Point3<f64> + Sync,
) -> Vec<Complex32> {
    let build = Build::detect();
    let mut data = vec![Complex32::new(0.0, 0.0); count];
    data.par_chunks_mut(chunk).enumerate().for_each_init(
        || Scratch::new(chunk),
        |scratch, (task, out)| {
            let n = out.len();
            for (v, ((x, y), z)) in scratch.voxels(n).enumerate() {
                let c = centre(task * chunk + v);
                (*x, *y, *z) = (c.x as f32, c.y as f32, c.z as f32);
            }
            build.accumulate(chans, focus, scratch, out);
        },
    );
    data
}

/// Points a task images, so that the inner loops run long.
const TASK_POINTS: usize = 512;

impl RadarImager for BackProjection {
    fn image(&self, capture: &SarCapture, grid: &VoxelGrid) -> Result<RadarVolume> {
        let count = grid
            .voxel_count()
            .filter(|&n| n > 0)
            .ok_or_else(|| CoreError::invalid("voxel grid", "empty or overflowing"))?;
        let (chans, focus) = self.prepare(capture)?;
        // Tasks of whole x rows.
        let nx = grid.dims[0];
        let chunk = nx * TASK_POINTS.div_ceil(nx);
        let data = back_project(&chans, focus, count, chunk, |v| grid.centre_at(v));
        RadarVolume::new(*grid, data)
    }

    fn image_voxels(
        &self,
        capture: &SarCapture,
        grid: &VoxelGrid,
        voxels: &[usize],
    ) -> Result<RadarVolume> {
        grid.check_voxels(voxels)?;
        let (chans, focus) = self.prepare(capture)?;
        let values = back_project(&chans, focus, voxels.len(), TASK_POINTS, |v| {
            grid.centre_at(voxels[v])
        });
        RadarVolume::sparse(*grid, voxels, values)
    }
}
