//! The thin-plate spline's radial basis, evaluated over whole slices of squared distances so
//! that the loops vectorise: `phi = q ln q` with `q = r^2` in 2-D (MATLAB `tpaps`'s
//! `r^2 ln r^2`) and `phi = -r` in 3-D. The 2-D basis needs a logarithm per pair, the bulk of a
//! small spline's fit and evaluation, so it uses [`ln_positive`], a branch-free logarithm that
//! the compiler turns into SIMD code (the platform's `ln` is a library call per value).

/// `ln x` for positive, finite, normal `x`, to within one unit in the last place of `f64::ln`.
///
/// The reduction and polynomial of fdlibm's `e_log.c` (Sun Microsystems, 1993), written without
/// branches: `x = 2^k (1 + f)` with `1 + f` in `[sqrt(2)/2, sqrt(2))`, `s = f / (2 + f)`, and
/// `ln(1 + f) = f - f^2/2 + s (f^2/2 + R(s^2))` with `R` fdlibm's degree-14 minimax polynomial
/// (error below 2^-58.45 on that interval); `k ln 2` is added in two parts so it stays exact.
// The constants as fdlibm prints them, more digits than an f64 holds.
#[allow(clippy::excessive_precision)]
#[inline(always)]
pub fn ln_positive(x: f64) -> f64 {
    const LN2_HI: f64 = 6.931_471_803_691_238_164_90e-01;
    const LN2_LO: f64 = 1.908_214_929_270_587_700_02e-10;
    const LG: [f64; 7] = [
        6.666_666_666_666_735_130e-01,
        3.999_999_999_940_941_908e-01,
        2.857_142_874_366_239_149e-01,
        2.222_219_843_214_978_396e-01,
        1.818_357_216_161_805_012e-01,
        1.531_383_769_920_937_332e-01,
        1.479_819_860_511_658_591e-01,
    ];
    // The bits of sqrt(2)/2: shifting by them moves mantissas at or above sqrt(2) into the next
    // binade, so the exponent field below is k + 1023 and the mantissa lands in the interval.
    const SQRT_HALF: u64 = 0x3FE6_A09E_667F_3BCD;
    let u = x.to_bits().wrapping_add(0x3FF0_0000_0000_0000 - SQRT_HALF);
    // k as f64 without an integer conversion (which does not vectorise): 2^52 + e, minus.
    let k = f64::from_bits((u >> 52) | 0x4330_0000_0000_0000) - (4_503_599_627_370_496.0 + 1023.0);
    let f = f64::from_bits((u & 0x000F_FFFF_FFFF_FFFF) + SQRT_HALF) - 1.0;
    let s = f / (2.0 + f);
    let z = s * s;
    let w = z * z;
    let t1 = w * (LG[1] + w * (LG[3] + w * LG[5]));
    let t2 = z * (LG[0] + w * (LG[2] + w * (LG[4] + w * LG[6])));
    let hfsq = 0.5 * f * f;
    k * LN2_HI - ((hfsq - (s * (hfsq + t1 + t2) + k * LN2_LO)) - f)
}

/// Replaces each squared distance `q` in `values` by the `D`-dimensional basis at `r = sqrt(q)`:
/// `q ln q` in 2-D (0 at `q = 0`), `-sqrt(q)` in 3-D. On x86-64 processors with AVX2 and FMA
/// (detected at run time) the loop runs four values to an instruction instead of two.
pub fn basis_of_squared<const D: usize>(values: &mut [f64]) {
    if D == 2 {
        simd_dispatch!((values: &mut [f64]) -> () {
            for q in values.iter_mut() {
                let g = *q * ln_positive(*q);
                *q = if *q > 0.0 { g } else { 0.0 };
            }
        })
    } else {
        simd_dispatch!((values: &mut [f64]) -> () {
            for q in values.iter_mut() {
                *q = -q.sqrt();
            }
        })
    }
}
