//! Branch-free `f32` sine and cosine of a phase in turns, written so loops over arrays of
//! phases vectorise (the back-projection inner loop evaluates one per voxel and channel).

/// `t` rounded to the nearest integer, for `|t| < 2^22`: adding and subtracting `1.5 x 2^23`
/// leaves the integer part in the mantissa. Unlike `f32::round`, this compiles to two
/// additions on every x86-64 (the rounding instruction needs SSE4.1, so the portable build
/// calls libm) and vectorises.
#[inline(always)]
pub fn round_small(t: f32) -> f32 {
    const SHIFT: f32 = 12_582_912.0;
    (t + SHIFT) - SHIFT
}

/// A phase in turns less its nearest integer, in `[-1/2, 1/2]`, for `|t| < 2^51`: adding and
/// subtracting `1.5 x 2^52` rounds, in two additions that vectorise on every x86-64 (a
/// conversion to integers vectorises only with AVX-512DQ).
#[inline(always)]
pub fn wrap_turns(t: f64) -> f64 {
    const SHIFT: f64 = 6_755_399_441_055_744.0;
    t - ((t + SHIFT) - SHIFT)
}

/// `(sin 2 pi t, cos 2 pi t)` for `|t| < 2^22`, absolute error below 4e-6.
///
/// The phase is reduced to `[-1/2, 1/2]` turns, folded into `[-1/4, 1/4]` (where
/// `sin(pi - x) = sin x`, `cos(pi - x) = -cos x`), and the Taylor series to degree 9 / 10 is
/// evaluated there.
#[inline(always)]
pub fn sincos_turns(t: f32) -> (f32, f32) {
    let t = t - round_small(t);
    let fold = t.abs() > 0.25;
    let t = if fold { 0.5f32.copysign(t) - t } else { t };
    let x = std::f32::consts::TAU * t;
    let x2 = x * x;
    let s = x
        * (1.0
            + x2 * (-1.0 / 6.0
                + x2 * (1.0 / 120.0 + x2 * (-1.0 / 5040.0 + x2 * (1.0 / 362_880.0)))));
    let c = 1.0
        + x2 * (-0.5
            + x2 * (1.0 / 24.0
                + x2 * (-1.0 / 720.0 + x2 * (1.0 / 40_320.0 + x2 * (-1.0 / 3_628_800.0)))));
    (s, if fold { -c } else { c })
}
