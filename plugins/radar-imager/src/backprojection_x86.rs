//! Back projection's accumulate pass in AVX2 and FMA intrinsics, and in AVX-512 ones: for eight
//! (sixteen) voxels at a time, the two range-profile samples around each voxel's bin are gathered (a complex sample is one
//! 64-bit element), interpolated linearly, multiplied by the voxel's matched weight and added
//! to its sum, all in registers, with the samples kept interleaved (`re, im`) as the profile
//! and the sums store them. Bins outside the profile, negative or NaN contribute nothing, as
//! [`crate::range::sample_at`] has it.

use num_complex::Complex32;
use std::arch::x86_64::*;

/// `out[v] += sample_at(profile, bin[v]) * (wr[v] + j wi[v])` for every voxel `v`.
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[target_feature(enable = "avx2,fma")]
pub unsafe fn accumulate(
    profile: &[Complex32],
    bin: &[f32],
    wr: &[f32],
    wi: &[f32],
    out: &mut [Complex32],
) {
    let n = out.len().min(bin.len()).min(wr.len()).min(wi.len());
    // A bin b is inside when 0 <= b < len - 1 (so that floor(b) + 1 is a sample).
    let end = _mm256_set1_ps(profile.len().saturating_sub(1) as f32);
    let zero = _mm256_setzero_ps();
    let low = _mm256_setr_epi32(0, 0, 1, 1, 2, 2, 3, 3);
    let high = _mm256_setr_epi32(4, 4, 5, 5, 6, 6, 7, 7);
    let base = profile.as_ptr() as *const i64;
    let mut v = 0;
    while v + 8 <= n {
        // SAFETY: v + 8 <= n bounds every load and store; gathered lanes are masked to bins
        // inside the profile.
        unsafe {
            let b = _mm256_loadu_ps(bin.as_ptr().add(v));
            let inside = _mm256_and_ps(
                _mm256_cmp_ps::<_CMP_GE_OQ>(b, zero),
                _mm256_cmp_ps::<_CMP_LT_OQ>(b, end),
            );
            let i = _mm256_and_si256(_mm256_cvttps_epi32(b), _mm256_castps_si256(inside));
            // Zero outside, where b may be NaN or infinite.
            let f = _mm256_and_ps(_mm256_sub_ps(b, _mm256_cvtepi32_ps(i)), inside);
            let mask = _mm256_castps_si256(inside);
            let (s_low, s_high) = (
                samples(
                    base,
                    _mm256_castsi256_si128(i),
                    _mm256_castsi256_si128(mask),
                ),
                samples(
                    base,
                    _mm256_extracti128_si256::<1>(i),
                    _mm256_extracti128_si256::<1>(mask),
                ),
            );
            let (r, q) = (
                _mm256_loadu_ps(wr.as_ptr().add(v)),
                _mm256_loadu_ps(wi.as_ptr().add(v)),
            );
            let o = out.as_mut_ptr().add(v) as *mut f32;
            for (half, (a, c), lanes) in [(0, s_low, low), (4, s_high, high)] {
                let fd = _mm256_permutevar8x32_ps(f, lanes);
                // s = a + (c - a) f, then s (wr + j wi) = (re wr - im wi, im wr + re wi).
                let s = _mm256_fmadd_ps(_mm256_sub_ps(c, a), fd, a);
                let swapped = _mm256_permute_ps::<0b1011_0001>(s);
                let m = _mm256_fmaddsub_ps(
                    s,
                    _mm256_permutevar8x32_ps(r, lanes),
                    _mm256_mul_ps(swapped, _mm256_permutevar8x32_ps(q, lanes)),
                );
                let at = o.add(2 * half);
                _mm256_storeu_ps(at, _mm256_add_ps(_mm256_loadu_ps(at), m));
            }
        }
        v += 8;
    }
    for v in v..n {
        out[v] += crate::range::sample_at(profile, bin[v]) * Complex32::new(wr[v], wi[v]);
    }
}

/// The samples at four bins `i` and at `i + 1`, as two registers of four interleaved complex
/// values; lanes whose `mask` is clear read nothing and give zeros.
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn samples(base: *const i64, i: __m128i, mask: __m128i) -> (__m256, __m256) {
    let wide = _mm256_cvtepi32_epi64(mask);
    let zero = _mm256_setzero_si256();
    // SAFETY: the caller's mask keeps every read lane's i and i + 1 inside the profile.
    unsafe {
        let a = _mm256_mask_i32gather_epi64::<8>(zero, base, i, wide);
        let c = _mm256_mask_i32gather_epi64::<8>(zero, base.add(1), i, wide);
        (_mm256_castsi256_ps(a), _mm256_castsi256_ps(c))
    }
}

/// [`accumulate`] with AVX-512: sixteen voxels a step, eight complex samples a gather.
///
/// # Safety
/// The CPU must have AVX-512F, AVX2 and FMA.
#[target_feature(enable = "avx512f,avx2,fma")]
pub unsafe fn accumulate_512(
    profile: &[Complex32],
    bin: &[f32],
    wr: &[f32],
    wi: &[f32],
    out: &mut [Complex32],
) {
    let n = out.len().min(bin.len()).min(wr.len()).min(wi.len());
    let end = _mm512_set1_ps(profile.len().saturating_sub(1) as f32);
    let zero = _mm512_setzero_ps();
    let low = _mm512_setr_epi32(0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6, 6, 7, 7);
    let high = _mm512_setr_epi32(8, 8, 9, 9, 10, 10, 11, 11, 12, 12, 13, 13, 14, 14, 15, 15);
    let base = profile.as_ptr() as *const i64;
    let mut v = 0;
    while v + 16 <= n {
        // SAFETY: v + 16 <= n bounds every load and store; gathered lanes are masked to bins
        // inside the profile.
        unsafe {
            let b = _mm512_loadu_ps(bin.as_ptr().add(v));
            let inside = _mm512_cmp_ps_mask::<_CMP_GE_OQ>(b, zero)
                & _mm512_cmp_ps_mask::<_CMP_LT_OQ>(b, end);
            let i = _mm512_maskz_cvttps_epi32(inside, b);
            // Zero outside, where b may be NaN or infinite.
            let f = _mm512_maskz_sub_ps(inside, b, _mm512_cvtepi32_ps(i));
            let (r, q) = (
                _mm512_loadu_ps(wr.as_ptr().add(v)),
                _mm512_loadu_ps(wi.as_ptr().add(v)),
            );
            let o = out.as_mut_ptr().add(v) as *mut f32;
            let halves = [
                (_mm512_castsi512_si256(i), inside as u8, low, 0),
                (
                    _mm512_extracti64x4_epi64::<1>(i),
                    (inside >> 8) as u8,
                    high,
                    16,
                ),
            ];
            for (index, mask, lanes, at) in halves {
                let z = _mm512_setzero_si512();
                let a = _mm512_castsi512_ps(_mm512_mask_i32gather_epi64::<8>(z, mask, index, base));
                let c = _mm512_castsi512_ps(_mm512_mask_i32gather_epi64::<8>(
                    z,
                    mask,
                    index,
                    base.add(1),
                ));
                let s = _mm512_fmadd_ps(_mm512_sub_ps(c, a), _mm512_permutexvar_ps(lanes, f), a);
                let swapped = _mm512_permute_ps::<0b1011_0001>(s);
                let m = _mm512_fmaddsub_ps(
                    s,
                    _mm512_permutexvar_ps(lanes, r),
                    _mm512_mul_ps(swapped, _mm512_permutexvar_ps(lanes, q)),
                );
                _mm512_storeu_ps(o.add(at), _mm512_add_ps(_mm512_loadu_ps(o.add(at)), m));
            }
        }
        v += 16;
    }
    // The last voxels, eight at a time and then one by one.
    // SAFETY: the caller's CPU has AVX2 and FMA.
    unsafe { accumulate(profile, &bin[v..n], &wr[v..n], &wi[v..n], &mut out[v..n]) }
}
