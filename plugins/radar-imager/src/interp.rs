//! Interpolation kernels: Keys cubic convolution along a line (Stolt mapping) and trilinear
//! lookup in a regularly sampled volume.
//!
//! Trilinear lookup is meant for magnitudes: a focused radar image carries a carrier phase that
//! turns by up to `2 k` radians per metre, which linear interpolation of complex values would
//! average away.

use num_complex::Complex32;
use std::ops::{Add, Mul, Sub};

/// Keys' cubic convolution weights (`a = -1/2`, Catmull-Rom; exact for quadratics) of the
/// samples at offsets -1, 0, 1 and 2 for a point a fraction `f` in `[0, 1)` past sample 0, in
/// `f32` or `f64`.
#[inline(always)]
pub fn keys_weights<T>(f: T) -> [T; 4]
where
    T: Copy + From<f32> + Add<Output = T> + Sub<Output = T> + Mul<Output = T>,
{
    let c = |v: f32| T::from(v);
    let f2 = f * f;
    [
        ((c(-0.5) * f + c(1.0)) * f - c(0.5)) * f,
        (c(1.5) * f - c(2.5)) * f2 + c(1.0),
        ((c(-1.5) * f + c(2.0)) * f + c(0.5)) * f,
        (c(0.5) * f - c(0.5)) * f2,
    ]
}

/// Cubic interpolation of `line` at fractional index `t` (edge samples repeated), `None`
/// outside `[0, len - 1]`.
#[inline]
pub fn cubic(line: &[Complex32], t: f32) -> Option<Complex32> {
    if !(t >= 0.0 && t <= (line.len() - 1) as f32) {
        return None;
    }
    let i = t as usize;
    let w = keys_weights(t - i as f32);
    let last = line.len() - 1;
    let at = |d: usize| line[(i + d).saturating_sub(1).min(last)];
    Some(at(0) * w[0] + at(1) * w[1] + at(2) * w[2] + at(3) * w[3])
}

/// Trilinear lookup at fractional indices `(fi, fj, fk)` of a volume with dims `[nx, ny, nz]`,
/// x fastest, whose value at flat index `i` is `value(i)` (so a derived quantity, such as a
/// magnitude, is formed only at the eight corners); axes flagged in `wrap` are periodic, others
/// are zero outside.
pub fn trilinear<T>(value: impl Fn(usize) -> T, dims: [usize; 3], f: [f64; 3], wrap: [bool; 3]) -> T
where
    T: Copy + Default + std::ops::AddAssign + std::ops::Mul<f32, Output = T>,
{
    let mut idx = [[0usize; 2]; 3];
    let mut w = [[0f32; 2]; 3];
    for a in 0..3 {
        let n = dims[a] as isize;
        if n == 1 {
            w[a] = [0.5, 0.5];
            continue;
        }
        let fl = f[a].floor();
        let frac = (f[a] - fl) as f32;
        let i0 = fl as isize;
        for (s, i) in [i0, i0 + 1].into_iter().enumerate() {
            let weight = if s == 0 { 1.0 - frac } else { frac };
            let i = if wrap[a] {
                i.rem_euclid(n)
            } else if (0..n).contains(&i) {
                i
            } else {
                idx[a][s] = 0;
                w[a][s] = 0.0;
                continue;
            };
            idx[a][s] = i as usize;
            w[a][s] = weight;
        }
    }
    let mut acc = T::default();
    for (a, wa) in idx[2].iter().zip(w[2]) {
        for (b, wb) in idx[1].iter().zip(w[1]) {
            for (c, wc) in idx[0].iter().zip(w[0]) {
                let weight = wa * wb * wc;
                if weight != 0.0 {
                    acc += value((a * dims[1] + b) * dims[0] + c) * weight;
                }
            }
        }
    }
    acc
}
