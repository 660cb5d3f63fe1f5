//! The range migration's work per `k_y` (seed 001 eq 4.31): the z transform of the `k_y` slab,
//! the Stolt mapping of each `(k_y, k_z)` wavenumber line onto the uniform `k_x` grid, and the
//! inverse z transform evaluated straight at the grid's heights,
//! `spec[zq][m] = sum_qz Stolt(S)(k_y, k_z, k_x,m) exp(j k_z (z_q - z0))`. The loops are
//! compiled for each [`Build`] and the widest the CPU runs is used.

use crate::axis_fft::{AxisTransform, Scratch};
use crate::cpu::Build;
use crate::fastmath::{sincos_turns, wrap_turns};
use crate::interp::cubic;
use num_complex::Complex32;

/// Where one k_x sample of the Stolt mapping reads its wavenumber line: fractional index, the
/// phase (turns) that removes the demodulation and places the scene, and the Jacobian weight.
#[derive(Debug, Clone, Copy, Default)]
struct Tap {
    at: f32,
    turns: f32,
    weight: f32,
}

/// What every `k_y` slab shares.
pub(crate) struct Stolt<'a> {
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
    /// Inverse x FFT length.
    pub nx: usize,
    /// Gate start and demodulation centre, metres from the aperture.
    pub r0: f64,
    pub xc: f64,
    /// `exp(j k_z (z - z0))`, `[k_z][height]`.
    pub steering: Vec<Complex32>,
    pub heights: usize,
    pub z_transform: &'a AxisTransform,
}

/// Per-thread working memory of [`Stolt::slab`].
pub(crate) struct Buffers {
    scratch: Scratch,
    lines: Vec<Complex32>,
    column: Vec<Complex32>,
    taps: Vec<Tap>,
}

impl Stolt<'_> {
    pub(crate) fn buffers(&self) -> Buffers {
        // The direct z transform forms one line at a time; the FFT the whole slab.
        let lines = match self.z_transform.direct_weights() {
            Some(_) => self.samples,
            None => self.kz.len() * self.samples,
        };
        Buffers {
            scratch: self.z_transform.scratch(),
            lines: vec![Complex32::new(0.0, 0.0); lines],
            column: vec![Complex32::new(0.0, 0.0); self.band],
            taps: vec![Tap::default(); self.band],
        }
    }

    /// Adds slab `qy`'s image spectrum into `out` (`[height][k_x FFT index]`).
    pub(crate) fn slab(&self, build: Build, qy: usize, out: &mut [Complex32], b: &mut Buffers) {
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
        let n = self.samples;
        let half = self.band / 2;
        let slab = self.data.len() / self.ky.len();
        let src = &self.data[qy * slab..(qy + 1) * slab];
        let Buffers {
            scratch,
            lines: s,
            column,
            taps,
        } = b;
        // A short vertical aperture's z transform is a direct sum: each column forms only the
        // wavenumbers its Stolt taps read. Otherwise the slab goes through the FFT whole.
        let direct = self.z_transform.direct_weights();
        if direct.is_none() {
            self.z_transform.slab_into(src, n, s, scratch);
        }
        for (qz, kz_value) in self.kz.iter().enumerate() {
            let kappa2 = self.ky[qy].powi(2) + kz_value.powi(2);
            // Only k_x with k in the swept band: sqrt(4 k0^2 - kappa^2) .. sqrt(4 k1^2 - kappa^2).
            let lo = (4.0 * self.k0 * self.k0 - kappa2).max(0.0).sqrt();
            let hi = 4.0 * self.k_last * self.k_last - kappa2;
            if hi <= 0.0 {
                continue;
            }
            let m_lo = ((lo - self.kx_min) / self.dkx).ceil().max(0.0) as usize;
            let m_hi = (((hi.sqrt() - self.kx_min) / self.dkx).floor() as usize).min(self.band - 1);
            if m_lo > m_hi {
                continue;
            }
            let span = m_lo..m_hi + 1;
            // Three passes, each over contiguous arrays so that the first and last
            // vectorise: where each k_x samples the line, with its phase and the Jacobian
            // dk / dk_x = k_x / 4k (normalised to 1 at kappa = 0) of the change of variables;
            // the cubic gather; the rotation and weighting.
            for (m, w) in span.clone().zip(&mut taps[span.clone()]) {
                let kx = self.kx_min + m as f64 * self.dkx;
                let k = 0.5 * (kx * kx + kappa2).sqrt();
                *w = Tap {
                    at: ((k - self.k0) / self.dk) as f32,
                    turns: wrap_turns((kx * self.r0 - 2.0 * k * self.xc) / std::f64::consts::TAU)
                        as f32,
                    weight: (kx / (2.0 * k)) as f32,
                };
            }
            let line: &[Complex32] = match direct {
                None => &s[qz * n..(qz + 1) * n],
                Some(weights) => {
                    let column_line = &mut s[..n];
                    fill_taps_window(
                        column_line,
                        &taps[span.clone()],
                        src,
                        weights,
                        qz,
                        self.kz.len(),
                    );
                    column_line
                }
            };
            for (c, w) in column[span.clone()].iter_mut().zip(&taps[span.clone()]) {
                *c = cubic(line, w.at).unwrap_or_default();
            }
            for (c, w) in column[span.clone()].iter_mut().zip(&taps[span.clone()]) {
                let (sin, cos) = sincos_turns(w.turns);
                *c *= Complex32::new(cos * w.weight, sin * w.weight);
            }
            // k_x sample m goes to FFT index m - band/2 (mod nx): the span in at most
            // two contiguous runs, so the multiply-adds vectorise.
            let split = half.clamp(m_lo, m_hi + 1);
            let runs = [
                (m_lo..split, m_lo + self.nx - half),
                (split..m_hi + 1, split - half.min(split)),
            ];
            for (zq, steer) in self.steering[qz * self.heights..(qz + 1) * self.heights]
                .iter()
                .enumerate()
            {
                let row = &mut out[zq * self.nx..(zq + 1) * self.nx];
                for (span, at) in runs.iter().filter(|(r, _)| !r.is_empty()) {
                    let dst = &mut row[*at..*at + span.len()];
                    for (d, c) in dst.iter_mut().zip(&column[span.clone()]) {
                        *d += c * steer;
                    }
                }
            }
        }
    }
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

/// Forms the samples of one `(k_y, k_z)` wavenumber line that cubic interpolation at `taps`
/// reads (from the floor of the lowest tap inside the line less one to the floor of the
/// highest plus two): sample `k` is `sum_a src[a][k] weights[a][qz]`, the direct z transform of the slab
/// `src` (`[z][k]`, lines of `line.len()`) at output `qz` of `kz`. Other samples are left as
/// they are; nothing reads them.
#[inline(always)]
fn fill_taps_window(
    line: &mut [Complex32],
    taps: &[Tap],
    src: &[Complex32],
    weights: &[Complex32],
    qz: usize,
    kz: usize,
) {
    let n = line.len();
    let (low, high) = taps
        .iter()
        .map(|t| t.at)
        .filter(|&at| at >= 0.0 && at <= (n - 1) as f32)
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(l, h), at| {
            (l.min(at), h.max(at))
        });
    if low > high {
        return;
    }
    let lo = (low as usize).saturating_sub(1);
    let hi = (high as usize + 2).min(n - 1);
    line[lo..=hi].fill(Complex32::new(0.0, 0.0));
    for (row, w) in src.chunks_exact(n).zip(weights.chunks_exact(kz)) {
        let w = w[qz];
        for (v, x) in line[lo..=hi].iter_mut().zip(&row[lo..=hi]) {
            *v += x * w;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::axis_fft::signed;

    /// Every build this CPU runs maps a slab as the portable one does (to f32 rounding: FMA
    /// rounds once where the portable build rounds twice), for the direct z sum of a short
    /// aperture.
    #[test]
    fn every_build_maps_as_the_portable_one() {
        let (nz, n, nky, nkz, heights, nx) = (4, 32, 3, 16, 2, 64);
        let data: Vec<Complex32> = (0..nky * nz * n)
            .map(|i| Complex32::new((i as f32 * 0.3).sin(), (i as f32 * 0.7).cos()))
            .collect();
        let z_transform = AxisTransform::new(nz, 64, nkz);
        assert!(z_transform.direct_weights().is_some());
        let stolt = Stolt {
            data: &data,
            samples: n,
            ky: vec![0.0, 50.0, -50.0],
            kz: (0..nkz).map(|q| 40.0 * signed(q, nkz) as f64).collect(),
            k0: 1000.0,
            dk: 10.0,
            k_last: 1310.0,
            kx_min: 1990.0,
            dkx: 20.0,
            band: 40,
            nx,
            r0: 0.3,
            xc: 0.5,
            steering: (0..nkz * heights)
                .map(|i| Complex32::from_polar(1.0, i as f32 * 0.1))
                .collect(),
            heights,
            z_transform: &z_transform,
        };
        let image = |build: Build| -> Vec<Complex32> {
            let mut out = vec![Complex32::new(0.0, 0.0); nky * heights * nx];
            let mut b = stolt.buffers();
            for (qy, o) in out.chunks_exact_mut(heights * nx).enumerate() {
                stolt.slab(build, qy, o, &mut b);
            }
            out
        };
        let want = image(Build::Portable);
        let scale = want.iter().map(|v| v.norm()).fold(0.0, f32::max);
        assert!(scale > 1.0, "the slabs map to something");
        let got = image(Build::detect());
        for (i, (g, w)) in got.iter().zip(&want).enumerate() {
            assert!((g - w).norm() < 1e-4 * scale, "{i}: {g} vs {w}");
        }
    }
}
