//! Forward FFTs along one axis of a C-order 3D array, with zero padding in time and cropping
//! or padding in frequency (band-limited resampling), run in parallel over blocks of lines; and
//! the inverse transform along two axes, padded and cropped, that finishes the range migration.
//!
//! Lines are gathered a block at a time (neighbouring lines are neighbours in memory, so a
//! strided axis is still read in contiguous runs), transformed, and scattered back. A short
//! line zero-padded to a long period, of which few outputs are kept, is cheaper as a direct
//! DFT of its samples than as an FFT of the padded period; that is chosen when it costs less.

use num_complex::Complex32;
use rayon::prelude::*;
use rustfft::{Fft, FftPlanner};
use std::ops::Range;
use std::sync::Arc;

/// Lines transformed together.
const BLOCK: usize = 16;

/// One line's transform: `len` samples in, `out` values out.
enum Kernel {
    Fft {
        fft: Arc<dyn Fft<f32>>,
        /// The FFT bin each output takes (`None`: zero).
        bins: Vec<Option<usize>>,
    },
    /// `len x out` twiddles, row `a` the weights sample `a` contributes to each output.
    Direct(Vec<Complex32>),
}

impl Kernel {
    fn new(len: usize, plan: usize, out: usize) -> Self {
        // Measured on rustfft's AVX kernels against the vectorised direct sum: an FFT of the
        // padded period costs about as much as `plan log2 plan` multiply-adds of the direct
        // DFT's `len x out`.
        let fft_cost = plan as f64 * (plan as f64).log2().max(1.0);
        if ((len * out) as f64) >= fft_cost {
            let fft = FftPlanner::new().plan_fft_forward(plan);
            let bins = (0..out)
                .map(|q| output_frequency(q, plan, out).map(|f| f.rem_euclid(plan as i64) as usize))
                .collect();
            return Kernel::Fft { fft, bins };
        }
        let mut table = vec![Complex32::new(0.0, 0.0); out * len];
        for q in 0..out {
            let Some(f) = output_frequency(q, plan, out) else {
                continue;
            };
            for a in 0..len {
                let turns = (f * a as i64).rem_euclid(plan as i64) as f64 / plan as f64;
                let (s, c) = (-std::f64::consts::TAU * turns).sin_cos();
                table[a * out + q] = Complex32::new(c as f32, s as f32);
            }
        }
        Kernel::Direct(table)
    }

    /// Transforms `line` (its first `len` entries are the samples; it is `plan` long) into
    /// `result` (`out` long).
    fn apply(&self, line: &mut [Complex32], len: usize, result: &mut [Complex32]) {
        match self {
            Kernel::Direct(table) => {
                // Sample-major, so the inner loop runs over contiguous outputs and vectorises.
                result.fill(Complex32::new(0.0, 0.0));
                for (x, w) in line[..len].iter().zip(table.chunks_exact(result.len())) {
                    for (r, w) in result.iter_mut().zip(w) {
                        *r += x * w;
                    }
                }
            }
            Kernel::Fft { fft, bins } => {
                line[len..].fill(Complex32::new(0.0, 0.0));
                fft.process(line);
                for (r, b) in result.iter_mut().zip(bins) {
                    *r = b.map(|b| line[b]).unwrap_or_default();
                }
            }
        }
    }
}

/// The signed frequency output `q` holds (`None` beyond the period's band).
fn output_frequency(q: usize, plan: usize, out: usize) -> Option<i64> {
    let f = signed(q, out) as i64;
    (f.unsigned_abs() as usize <= plan / 2 && !(f > 0 && 2 * f as usize == plan)).then_some(f)
}

/// Transforms axis `axis` of `data` (dims `[d0, d1, d2]`): each line is zero-padded to `plan`
/// samples and transformed; the output line has `out` samples. For a forward transform those are
/// the `out` lowest signed frequencies (crop when `out < plan`, zero-filled when `out > plan`);
/// for an inverse one, the first `out` samples.
pub fn transform_axis(
    data: &[Complex32],
    dims: [usize; 3],
    axis: usize,
    plan: usize,
    out: usize,
) -> (Vec<Complex32>, [usize; 3]) {
    AxisTransform::new(dims[axis], plan, out).apply(data, dims, axis)
}

/// [`transform_axis`] planned once for lines of `len` samples, to run on many arrays.
pub struct AxisTransform {
    kernel: Kernel,
    len: usize,
    plan: usize,
    out: usize,
}

impl AxisTransform {
    pub fn new(len: usize, plan: usize, out: usize) -> Self {
        let plan = plan.max(len);
        AxisTransform {
            kernel: Kernel::new(len, plan, out),
            len,
            plan,
            out,
        }
    }

    /// Transforms axis `axis` of `data` (dims `[d0, d1, d2]`, `dims[axis]` the planned length).
    pub fn apply(
        &self,
        data: &[Complex32],
        dims: [usize; 3],
        axis: usize,
    ) -> (Vec<Complex32>, [usize; 3]) {
        debug_assert_eq!(dims[axis], self.len, "axis length differs from the plan");
        let (len, out) = (self.len, self.out);
        let outer: usize = dims[..axis].iter().product();
        let inner: usize = dims[axis + 1..].iter().product();
        let mut new_dims = dims;
        new_dims[axis] = out;
        let mut result = vec![Complex32::new(0.0, 0.0); outer * out * inner];
        if result.is_empty() || len == 0 {
            return (result, new_dims);
        }
        let tasks: Vec<(usize, usize)> = (0..outer)
            .flat_map(|o| (0..inner).step_by(BLOCK).map(move |i| (o, i)))
            .collect();
        // Each task's outputs, [q][line of the block].
        let blocks: Vec<Vec<Complex32>> = tasks
            .par_iter()
            .map_init(
                || self.scratch(),
                |scratch, &(o, i0)| {
                    let b = BLOCK.min(inner - i0);
                    let mut block = vec![Complex32::new(0.0, 0.0); out * b];
                    let slab = &data[o * len * inner..(o + 1) * len * inner];
                    self.block(slab, inner, i0, scratch, |q, bi, v| block[q * b + bi] = v);
                    block
                },
            )
            .collect();
        for (&(o, i0), block) in tasks.iter().zip(&blocks) {
            let b = BLOCK.min(inner - i0);
            for q in 0..out {
                let at = (o * out + q) * inner + i0;
                result[at..at + b].copy_from_slice(&block[q * b..(q + 1) * b]);
            }
        }
        (result, new_dims)
    }

    /// The direct DFT's weights, `[sample][output]`, when this transform is a direct sum (a
    /// short line zero-padded to a long period), so a caller needing few outputs of a line can
    /// form just those.
    pub fn direct_weights(&self) -> Option<&[Complex32]> {
        match &self.kernel {
            Kernel::Direct(table) => Some(table),
            Kernel::Fft { .. } => None,
        }
    }

    /// Working memory for [`Self::slab_into`].
    pub fn scratch(&self) -> Scratch {
        Scratch {
            lines: vec![Complex32::new(0.0, 0.0); BLOCK * self.plan],
            line_out: vec![Complex32::new(0.0, 0.0); self.out],
        }
    }

    /// Transforms one slab `src` (`[len][inner]`) into `dst` (`[out][inner]`) on this thread,
    /// for callers that parallelise over slabs themselves.
    pub fn slab_into(
        &self,
        src: &[Complex32],
        inner: usize,
        dst: &mut [Complex32],
        scratch: &mut Scratch,
    ) {
        for i0 in (0..inner).step_by(BLOCK) {
            self.block(src, inner, i0, scratch, |q, bi, v| {
                dst[q * inner + i0 + bi] = v
            });
        }
    }

    /// Lines `i0 .. i0 + BLOCK` of a slab, each output handed to `emit(q, line in block, v)`.
    fn block(
        &self,
        slab: &[Complex32],
        inner: usize,
        i0: usize,
        scratch: &mut Scratch,
        mut emit: impl FnMut(usize, usize, Complex32),
    ) {
        let (len, plan) = (self.len, self.plan);
        let b = BLOCK.min(inner - i0);
        for a in 0..len {
            let at = a * inner + i0;
            for (bi, v) in slab[at..at + b].iter().enumerate() {
                scratch.lines[bi * plan + a] = *v;
            }
        }
        for bi in 0..b {
            let line = &mut scratch.lines[bi * plan..(bi + 1) * plan];
            self.kernel.apply(line, len, &mut scratch.line_out);
            for (q, v) in scratch.line_out.iter().enumerate() {
                emit(q, bi, *v);
            }
        }
    }
}

/// The inverse FFTs of a spectrum `[d0][d1][band]` along its first and last axes, returned as
/// `[d0][d1][keep]`. Along the last axis sample `m` holds frequency `m - band/2`, and the line
/// is zero-padded to `padded` samples (band-limited interpolation), of which only `keep` are
/// returned. The first axis is transformed in place while the array is still the spectrum
/// (a narrow band, so a few times smaller than the result), each task taking a block of
/// columns; then each line along the last axis is padded, transformed and cropped in one pass
/// into the result: nothing the size of the padded array is held, and nothing is transposed.
pub fn inverse_first_and_last(
    mut data: Vec<Complex32>,
    dims: [usize; 3],
    padded: usize,
    keep: Range<usize>,
) -> Vec<Complex32> {
    let [d0, d1, band] = dims;
    let padded = padded.max(band);
    let keep = keep.start.min(padded)..keep.end.min(padded);
    let width = keep.len();
    if data.len() != d0 * d1 * band || data.is_empty() || width == 0 {
        return Vec::new();
    }
    let mut planner = FftPlanner::new();
    inverse_first_in_place(&mut data, d0, d1 * band, planner.plan_fft_inverse(d0));
    let last = planner.plan_fft_inverse(padded);
    let half = band / 2;
    let mut out = vec![Complex32::new(0.0, 0.0); d0 * d1 * width];
    out.par_chunks_mut(width)
        .zip(data.par_chunks(band))
        .for_each_init(
            || {
                let scratch = vec![Complex32::new(0.0, 0.0); last.get_inplace_scratch_len()];
                (vec![Complex32::new(0.0, 0.0); padded], scratch)
            },
            |(line, scratch), (out, row)| {
                line.fill(Complex32::new(0.0, 0.0));
                for (m, v) in row.iter().enumerate() {
                    line[(m + padded - half) % padded] = *v;
                }
                last.process_with_scratch(line, scratch);
                out.copy_from_slice(&line[keep.clone()]);
            },
        );
    out
}

/// `fft` (of `rows` samples) along the first axis of `data` (`[rows][columns]`), in place:
/// the rows are cut into blocks of [`BLOCK`] columns, and each task gathers its block's
/// columns into lines, transforms them and scatters them back.
fn inverse_first_in_place(
    data: &mut [Complex32],
    rows: usize,
    columns: usize,
    fft: Arc<dyn Fft<f32>>,
) {
    let blocks = columns.div_ceil(BLOCK);
    let mut tasks: Vec<Vec<&mut [Complex32]>> =
        (0..blocks).map(|_| Vec::with_capacity(rows)).collect();
    for row in data.chunks_mut(columns) {
        for (task, piece) in tasks.iter_mut().zip(row.chunks_mut(BLOCK)) {
            task.push(piece);
        }
    }
    tasks.par_iter_mut().for_each_init(
        || {
            let scratch = vec![Complex32::new(0.0, 0.0); fft.get_inplace_scratch_len()];
            (vec![Complex32::new(0.0, 0.0); BLOCK * rows], scratch)
        },
        |(lines, scratch), pieces| {
            let b = pieces.first().map_or(0, |p| p.len());
            for (a, piece) in pieces.iter().enumerate() {
                for (c, v) in piece.iter().enumerate() {
                    lines[c * rows + a] = *v;
                }
            }
            fft.process_with_scratch(&mut lines[..b * rows], scratch);
            for (a, piece) in pieces.iter_mut().enumerate() {
                for (c, v) in piece.iter_mut().enumerate() {
                    *v = lines[c * rows + a];
                }
            }
        },
    );
}

/// Per-thread buffers of an [`AxisTransform`].
pub struct Scratch {
    lines: Vec<Complex32>,
    line_out: Vec<Complex32>,
}

/// The signed frequency of FFT index `q` of `n`.
pub fn signed(q: usize, n: usize) -> isize {
    if q < n.div_ceil(2) {
        q as isize
    } else {
        q as isize - n as isize
    }
}
