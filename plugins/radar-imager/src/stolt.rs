//! The range migration's work per `k_y` (seed 001 eq 4.31): the z transform of the `k_y` slab,
//! the Stolt mapping of each `(k_y, k_z)` wavenumber line onto the uniform `k_x` grid, and the
//! inverse z transform evaluated straight at the grid's heights,
//! `spec[zq][m] = sum_qz Stolt(S)(k_y, k_z, k_x,m) exp(j k_z (z_q - z0))`, the slabs in
//! parallel. The loops are compiled for each [`Build`] and the widest the CPU runs is used.

use crate::axis_fft::{AxisTransform, Scratch, signed};
use crate::cpu::Build;
use crate::fastmath::{sincos_turns, wrap_turns};
use crate::interp::keys_weights;
use num_complex::Complex32;
use rayon::prelude::*;
use std::ops::Range;

/// Where each k_x sample of a span reads its wavenumber line (the sample index and the four
/// Keys weights around it), the phase (turns) that removes the demodulation and places the
/// scene, and the Jacobian weight, one array each so the loops that fill and read them
/// vectorise.
struct Taps {
    index: Vec<u32>,
    keys: [Vec<f32>; 4],
    turns: Vec<f32>,
    weight: Vec<f32>,
    /// `weight exp(j 2 pi turns)`.
    rotation: Vec<Complex32>,
}

/// What every `k_y` slab shares.
pub struct Stolt<'a> {
    /// The y-transformed data, `[k_y][z][k]`.
    pub data: &'a [Complex32],
    /// Fast-time samples (wavenumbers `k`) per line.
    pub samples: usize,
    /// The `k_y` and `k_z` of each index, rad/m.
    pub ky: Vec<f64>,
    pub kz: Vec<f64>,
    /// First wavenumber, spacing and last wavenumber of the sweep, rad/m.
    pub k0: f64,
    pub dk: f64,
    pub k_last: f64,
    /// The `k_x` grid: first value, spacing, samples kept.
    pub kx_min: f64,
    pub dkx: f64,
    pub band: usize,
    /// Gate start and demodulation centre, metres from the aperture.
    pub r0: f64,
    pub xc: f64,
    /// `exp(j k_z (z - z0))`, `[k_z][height]`.
    pub steering: Vec<Complex32>,
    pub heights: usize,
    pub z_transform: &'a AxisTransform,
}

/// Two mirrored pairs' columns `(A, B)`, held to be added to the heights together.
type Held = [[Vec<Complex32>; 2]; 2];

/// Per-thread working memory of [`Stolt::slab`].
pub struct Buffers {
    scratch: Scratch,
    /// The FFT path's z-transformed slab `[k_z][k]` and one padded line (see [`pad_ends`]);
    /// the direct path's two padded lines `C`, `S`.
    lines: Vec<Complex32>,
    /// One mapped column over the k_x band.
    column: Vec<Complex32>,
    /// Direct path: two mirrored pairs' columns `(A, B)` at their k_x samples, waiting to be
    /// added to the heights, and their spans and `k_z`.
    pending: Held,
    held: Vec<(Range<usize>, usize)>,
    taps: Taps,
    /// Direct path: one output's weights per node, real and imaginary parts.
    real: Vec<f32>,
    imag: Vec<f32>,
    /// Direct path: the `k_z` outputs to form, each with its mirror `-k_z` where the z
    /// transform's weights are the mirror's conjugates.
    pairs: Vec<(usize, Option<usize>)>,
}

impl Stolt<'_> {
    pub fn buffers(&self) -> Buffers {
        let n = self.samples;
        let nz = self.data.len() / (self.ky.len() * n).max(1);
        let (lines, pairs) = match self.z_transform.direct_weights() {
            Some(weights) => (
                2 * (n + 3),
                mirror_pairs(weights, nz, &self.steering, self.heights),
            ),
            None => (self.kz.len() * n + n + 3, Vec::new()),
        };
        let band = vec![Complex32::new(0.0, 0.0); self.band];
        let taps = vec![0.0; self.band];
        Buffers {
            scratch: self.z_transform.scratch(),
            lines: vec![Complex32::new(0.0, 0.0); lines],
            column: band.clone(),
            pending: [[band.clone(), band.clone()], [band.clone(), band.clone()]],
            held: Vec::with_capacity(2),
            taps: Taps {
                index: vec![0; self.band],
                keys: [taps.clone(), taps.clone(), taps.clone(), taps.clone()],
                turns: taps.clone(),
                weight: taps,
                rotation: band.clone(),
            },
            pairs,
            real: vec![0.0; nz],
            imag: vec![0.0; nz],
        }
    }

    /// The image spectrum, `[k_y][height][k_x sample]`: every slab mapped and summed over
    /// `k_z` into the heights (in parallel over the slabs).
    pub fn spectrum(&self, build: Build) -> Vec<Complex32> {
        let size = self.heights * self.band;
        let mut spec = vec![Complex32::new(0.0, 0.0); self.ky.len() * size];
        spec.par_chunks_mut(size).enumerate().for_each_init(
            || self.buffers(),
            |b, (qy, out)| self.slab(build, qy, out, b),
        );
        spec
    }

    /// Adds slab `qy`'s image spectrum into `out` (`[height][k_x sample]`).
    fn slab(&self, build: Build, qy: usize, out: &mut [Complex32], b: &mut Buffers) {
        match build {
            Build::Portable => self.slab_loops(qy, out, b),
            // SAFETY: `Build::detect` found these features on this CPU.
            #[cfg(target_arch = "x86_64")]
            Build::Avx2 => unsafe { slab_avx2(self, qy, out, b) },
            #[cfg(target_arch = "x86_64")]
            Build::Avx512 => unsafe { slab_avx512(self, qy, out, b) },
        }
    }

    #[inline(always)]
    fn slab_loops(&self, qy: usize, out: &mut [Complex32], b: &mut Buffers) {
        match self.z_transform.direct_weights() {
            Some(weights) => self.slab_direct(qy, out, b, weights),
            None => self.slab_fft(qy, out, b),
        }
    }

    /// Slab `qy` of the y-transformed data, `[z][k]`.
    fn source(&self, qy: usize) -> &[Complex32] {
        let slab = self.data.len() / self.ky.len();
        &self.data[qy * slab..(qy + 1) * slab]
    }

    /// The k_x support of the line of `kappa^2 = k_y^2 + k_z^2`: where
    /// `k = sqrt(k_x^2 + kappa^2) / 2` lies in the sweep, `sqrt(4 k0^2 - kappa^2) ..
    /// sqrt(4 k1^2 - kappa^2)`; `None` where it is evanescent.
    #[inline(always)]
    fn support(&self, kappa2: f64) -> Option<(f64, f64)> {
        let lo = (4.0 * self.k0 * self.k0 - kappa2).max(0.0).sqrt();
        let hi = 4.0 * self.k_last * self.k_last - kappa2;
        (hi > 0.0).then(|| (lo, hi.sqrt()))
    }

    /// The k_x samples whose cells (`k_x +- dk_x / 2`) overlap the line's support.
    #[inline(always)]
    fn span(&self, kappa2: f64) -> Option<Range<usize>> {
        let (lo, hi) = self.support(kappa2)?;
        let cell = |kx: f64| (kx - self.kx_min) / self.dkx;
        let m_lo = (cell(lo) - 0.5).floor() + 1.0;
        let m_hi = (cell(hi) + 0.5).ceil() - 1.0;
        let m_hi = m_hi.min(self.band as f64 - 1.0);
        (m_lo.max(0.0) <= m_hi).then(|| m_lo.max(0.0) as usize..m_hi as usize + 1)
    }

    /// Fills `taps[..span.len()]` for the line of `kappa^2 = k_y^2 + k_z^2`: the index of
    /// `k = sqrt(k_x^2 + kappa^2) / 2` with its Keys weights, the phase `k_x r0 - 2 k x_c`, the
    /// Jacobian `dk / dk_x = k_x / 4k` of the change of variables (normalised to 1 at
    /// `kappa = 0`) times the fraction of the sample's cell inside the support, and the
    /// rotation they make. The inverse x FFT is a midpoint sum over the cells; without the
    /// fraction, a sweep's hard edges (no window) move by up to a cell from one `(k_y, k_z)`
    /// line to the next, which ripples the image across the aperture (by about 2 % on the
    /// vertical cut at 0.6 m of seed 001's aperture). A cell reaching past the support reads
    /// the line at its end.
    #[inline(always)]
    fn fill_taps(&self, kappa2: f64, span: &Range<usize>, taps: &mut Taps) {
        let Some((lo, hi)) = self.support(kappa2) else {
            return;
        };
        let len = span.len();
        let Taps {
            index,
            keys: [w0, w1, w2, w3],
            turns,
            weight,
            rotation,
        } = taps;
        // Sliced to the span, so the loop's indexing needs no bounds checks and vectorises.
        let (index, turns, weight) = (&mut index[..len], &mut turns[..len], &mut weight[..len]);
        let (w0, w1, w2, w3) = (
            &mut w0[..len],
            &mut w1[..len],
            &mut w2[..len],
            &mut w3[..len],
        );
        let last = (self.samples - 1) as f32;
        let half = 0.5 * self.dkx;
        // Reciprocals, so the loop divides once per tap (a vector division costs as much as
        // a dozen multiplications).
        let (per_dk, per_dkx) = (1.0 / self.dk, 1.0 / self.dkx);
        let per_turn = 1.0 / std::f64::consts::TAU;
        for j in 0..len {
            let kx = self.kx_min + (span.start + j) as f64 * self.dkx;
            let k = 0.5 * (kx * kx + kappa2).sqrt();
            let inside = ((kx + half).min(hi) - (kx - half).max(lo)) * per_dkx;
            let a = (((k - self.k0) * per_dk) as f32).max(0.0).min(last);
            // SAFETY: `a` is in `[0, last]` (max and min return the number, never a NaN),
            // so it truncates to an i32; the checked cast's NaN and range handling would stop
            // the loop from vectorising.
            let i = unsafe { a.to_int_unchecked::<i32>() };
            let w = keys_weights(a - i as f32);
            index[j] = i as u32;
            (w0[j], w1[j], w2[j], w3[j]) = (w[0], w[1], w[2], w[3]);
            turns[j] = wrap_turns((kx * self.r0 - 2.0 * k * self.xc) * per_turn) as f32;
            weight[j] = (kx / (2.0 * k) * inside.clamp(0.0, 1.0)) as f32;
        }
        for ((r, t), w) in rotation[..len].iter_mut().zip(&*turns).zip(&*weight) {
            let (sin, cos) = sincos_turns(*t);
            *r = Complex32::new(cos * w, sin * w);
        }
    }

    /// Rotates and weights a mapped column in place by the taps' rotations.
    #[inline(always)]
    fn rotate(column: &mut [Complex32], taps: &Taps) {
        for (c, r) in column.iter_mut().zip(&taps.rotation) {
            *c *= r;
        }
    }

    /// A slab whose z transform is an FFT: the whole slab is transformed, then each
    /// `(k_y, k_z)` line is mapped and summed into every height.
    #[inline(always)]
    fn slab_fft(&self, qy: usize, out: &mut [Complex32], b: &mut Buffers) {
        let n = self.samples;
        let Buffers {
            scratch,
            lines,
            column,
            taps,
            ..
        } = b;
        let (transformed, padded) = lines.split_at_mut(self.kz.len() * n);
        self.z_transform
            .slab_into(self.source(qy), n, transformed, scratch);
        for (qz, kz_value) in self.kz.iter().enumerate() {
            let kappa2 = self.ky[qy].powi(2) + kz_value.powi(2);
            let Some(span) = self.span(kappa2) else {
                continue;
            };
            self.fill_taps(kappa2, &span, taps);
            padded[1..=n].copy_from_slice(&transformed[qz * n..(qz + 1) * n]);
            pad_ends(padded);
            let column = &mut column[..span.len()];
            interpolate(padded, taps, column);
            self.add_column(out, qz, &span, column, taps);
        }
    }

    /// Rotates a mapped line's column (`column`, the values at `span`) and adds it to every
    /// height, steered by `k_z` index `qz`.
    #[inline(always)]
    fn add_column(
        &self,
        out: &mut [Complex32],
        qz: usize,
        span: &Range<usize>,
        column: &mut [Complex32],
        taps: &Taps,
    ) {
        Self::rotate(column, taps);
        let steering = &self.steering[qz * self.heights..(qz + 1) * self.heights];
        for (row, steer) in out.chunks_exact_mut(self.band).zip(steering) {
            for (d, c) in row[span.clone()].iter_mut().zip(column.iter()) {
                *d += c * steer;
            }
        }
    }

    /// A slab of a short aperture, whose z transform is a direct sum over its `nz` nodes,
    /// `S(k_z) = sum_a w_a(k_z) s_a` with `w_a(-k_z) = conj(w_a(k_z))`. `k_z` and `-k_z` map
    /// onto the same taps (the same `kappa^2`), so they are formed together from two lines,
    /// `C = sum_a Re(w_a) s_a` and `S = -sum_a Im(w_a) s_a` (real weights): `S(k_z) = C - jS`
    /// and `S(-k_z) = C + jS`, each interpolated once at the taps. With the rotation `r` and
    /// the steering `exp(j k_z dz) = c + js` (its conjugate for `-k_z`) the pair adds
    /// `2 r (C c + S s)` to each height: two real multiply-adds per sample instead of two
    /// complex ones.
    #[inline(always)]
    fn slab_direct(
        &self,
        qy: usize,
        out: &mut [Complex32],
        b: &mut Buffers,
        weights: &[Complex32],
    ) {
        let n = self.samples;
        let kzn = self.kz.len();
        let src = self.source(qy);
        let Buffers {
            lines,
            column,
            pending,
            held,
            taps,
            pairs,
            real,
            imag,
            ..
        } = b;
        let (c_line, s_line) = lines.split_at_mut(n + 3);
        for &(qz, mirror) in pairs.iter() {
            let kappa2 = self.ky[qy].powi(2) + self.kz[qz].powi(2);
            let Some(span) = self.span(kappa2) else {
                continue;
            };
            self.fill_taps(kappa2, &span, taps);
            let len = span.len();
            let index = &taps.index[..len];
            // The samples the taps read, and the padded range that holds them.
            let (low, high) = index
                .iter()
                .fold((u32::MAX, 0), |(l, h), &i| (l.min(i), h.max(i)));
            let reads = (low as usize).saturating_sub(1)..(high as usize + 3).min(n);
            let padded = reads.start + 1..reads.end + 1;
            let column_weights = weights.chunks_exact(kzn).map(|w| w[qz]);
            if mirror.is_none() {
                let line = &mut c_line[padded.clone()];
                line.fill(Complex32::new(0.0, 0.0));
                for (row, w) in src.chunks_exact(n).zip(column_weights) {
                    for (c, v) in line.iter_mut().zip(&row[reads.clone()]) {
                        *c += v * w;
                    }
                }
                pad_ends(c_line);
                let column = &mut column[..len];
                interpolate(c_line, taps, column);
                self.add_column(out, qz, &span, column, taps);
                continue;
            }
            for (a, w) in column_weights.enumerate() {
                (real[a], imag[a]) = (w.re, -w.im);
            }
            mix_real(
                src,
                n,
                reads.clone(),
                (&real[..], &imag[..]),
                (&mut c_line[padded.clone()], &mut s_line[padded.clone()]),
            );
            pad_ends(c_line);
            pad_ends(s_line);
            // Pairs are added to the heights two at a time, each column held (rotated) at its
            // k_x samples, so each output sample is read and written once per two pairs.
            let [a, b] = &mut pending[held.len()];
            for (line, column) in [
                (&*c_line, &mut a[span.clone()]),
                (&*s_line, &mut b[span.clone()]),
            ] {
                interpolate(line, taps, column);
                Self::rotate(column, taps);
            }
            held.push((span, qz));
            if held.len() == 2 {
                self.add_held(out, pending, held);
                held.clear();
            }
        }
        if !held.is_empty() {
            self.add_held(out, pending, held);
            held.clear();
        }
    }

    /// Adds one or two held mirrored pairs to every height: `2 (A c + B s)` per pair, its
    /// columns `A = r C`, `B = r S` at their k_x samples `spans` and `(c, s)` its steering.
    /// Two pairs are added over the union of their spans, each column zero outside its own.
    #[inline(always)]
    fn add_held(&self, out: &mut [Complex32], pending: &mut Held, held: &[(Range<usize>, usize)]) {
        let steer = |qz: usize, zq: usize| {
            let s = self.steering[qz * self.heights + zq];
            (2.0 * s.re, 2.0 * s.im)
        };
        let [[a0, b0], [a1, b1]] = pending;
        match held {
            [(span, qz)] => {
                for (zq, row) in out.chunks_exact_mut(self.band).enumerate() {
                    let (c, s) = steer(*qz, zq);
                    let columns = a0[span.clone()].iter().zip(&b0[span.clone()]);
                    for (d, (a, b)) in row[span.clone()].iter_mut().zip(columns) {
                        *d += a * c + b * s;
                    }
                }
            }
            [(s0, q0), (s1, q1)] => {
                let union = s0.start.min(s1.start)..s0.end.max(s1.end);
                for (column, own) in [
                    (&mut *a0, s0),
                    (&mut *b0, s0),
                    (&mut *a1, s1),
                    (&mut *b1, s1),
                ] {
                    column[union.start..own.start].fill(Complex32::new(0.0, 0.0));
                    column[own.end..union.end].fill(Complex32::new(0.0, 0.0));
                }
                let u = union.clone();
                for (zq, row) in out.chunks_exact_mut(self.band).enumerate() {
                    let ((c0, s0), (c1, s1)) = (steer(*q0, zq), steer(*q1, zq));
                    let first = a0[u.clone()].iter().zip(&b0[u.clone()]);
                    let second = a1[u.clone()].iter().zip(&b1[u.clone()]);
                    for ((d, (a, b)), (e, f)) in row[u.clone()].iter_mut().zip(first).zip(second) {
                        *d += a * c0 + b * s0 + e * c1 + f * s1;
                    }
                }
            }
            _ => {}
        }
    }
}

/// The two real-weighted sums of the rows of `src` (`[node][k]`, lines of `n`) over the
/// samples `reads`: `out.0 = sum_a w.0[a] src[a]`, `out.1 = sum_a w.1[a] src[a]`. Eight samples
/// at a time are summed over every node in registers and stored once.
#[inline(always)]
fn mix_real(
    src: &[Complex32],
    n: usize,
    reads: Range<usize>,
    w: (&[f32], &[f32]),
    out: (&mut [Complex32], &mut [Complex32]),
) {
    const LANES: usize = 8;
    let (c, s) = out;
    let full = c.len() / LANES * LANES;
    for at in (0..full).step_by(LANES) {
        let mut acc = [[Complex32::new(0.0, 0.0); LANES]; 2];
        for ((row, wc), ws) in src.chunks_exact(n).zip(w.0).zip(w.1) {
            let row: &[Complex32; LANES] = row[reads.start + at..][..LANES].try_into().unwrap();
            for l in 0..LANES {
                acc[0][l] += row[l] * wc;
                acc[1][l] += row[l] * ws;
            }
        }
        c[at..at + LANES].copy_from_slice(&acc[0]);
        s[at..at + LANES].copy_from_slice(&acc[1]);
    }
    c[full..].fill(Complex32::new(0.0, 0.0));
    s[full..].fill(Complex32::new(0.0, 0.0));
    for ((row, wc), ws) in src.chunks_exact(n).zip(w.0).zip(w.1) {
        let row = &row[reads.start + full..reads.end];
        for ((c, s), v) in c[full..].iter_mut().zip(s[full..].iter_mut()).zip(row) {
            *c += v * wc;
            *s += v * ws;
        }
    }
}

/// Completes a padded line (`n + 3` long, samples at `1..=n`): its first sample repeated
/// before it and its last twice after, so a tap at index `i` reads padded samples `i .. i + 4`
/// (samples `i - 1 .. i + 2`, clamped at the ends).
#[inline(always)]
fn pad_ends(line: &mut [Complex32]) {
    let n = line.len() - 3;
    line[0] = line[1];
    (line[n + 1], line[n + 2]) = (line[n], line[n]);
}

/// Keys cubic interpolation of a padded line (its first sample before it, its last twice
/// after) at the taps, into `out` (one value per tap).
#[inline(always)]
fn interpolate(line: &[Complex32], taps: &Taps, out: &mut [Complex32]) {
    let len = out.len();
    let [w0, w1, w2, w3] = taps.keys.each_ref().map(|w| &w[..len]);
    for (j, (o, &i)) in out.iter_mut().zip(&taps.index[..len]).enumerate() {
        let s: &[Complex32; 4] = line[i as usize..][..4].try_into().unwrap();
        *o = s[0] * w0[j] + s[1] * w1[j] + s[2] * w2[j] + s[3] * w3[j];
    }
}

/// The `k_z` outputs of a direct z transform (`weights`, `[node][output]`) to form: each
/// positive frequency with its mirror when the mirror's weights and steering (`[k_z][height]`)
/// are its conjugates (they are, but for a period's Nyquist frequency), and every other output
/// alone.
fn mirror_pairs(
    weights: &[Complex32],
    nz: usize,
    steering: &[Complex32],
    heights: usize,
) -> Vec<(usize, Option<usize>)> {
    let kzn = weights.len() / nz.max(1);
    let conjugate = |q: usize, p: usize| {
        let mirrored = |a: Complex32, b: Complex32| (a - b.conj()).norm() <= 1e-6;
        weights.chunks_exact(kzn).all(|w| mirrored(w[p], w[q]))
            && (0..heights).all(|h| mirrored(steering[p * heights + h], steering[q * heights + h]))
    };
    let mirror = |q: usize| {
        let f = signed(q, kzn);
        let p = (kzn - q) % kzn;
        (f != 0 && signed(p, kzn) == -f && conjugate(q, p)).then_some(p)
    };
    (0..kzn)
        .filter_map(|q| match mirror(q) {
            Some(p) if signed(q, kzn) > 0 => Some((q, Some(p))),
            Some(_) => None,
            None => Some((q, None)),
        })
        .collect()
}

/// [`Stolt::slab`] compiled for AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn slab_avx2(st: &Stolt, qy: usize, out: &mut [Complex32], b: &mut Buffers) {
    st.slab_loops(qy, out, b)
}

/// [`Stolt::slab`] compiled for AVX-512F, AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx2,fma")]
fn slab_avx512(st: &Stolt, qy: usize, out: &mut [Complex32], b: &mut Buffers) {
    st.slab_loops(qy, out, b)
}
