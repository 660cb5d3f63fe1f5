//! FFTs along one axis of a C-order 3D array, with zero padding in time and cropping or
//! padding in frequency (band-limited resampling), run in parallel over the outer axis.

use num_complex::Complex32;
use rayon::prelude::*;
use rustfft::FftPlanner;

/// Transform direction.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    Forward,
    Inverse,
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
    direction: Direction,
) -> (Vec<Complex32>, [usize; 3]) {
    let outer: usize = dims[..axis].iter().product();
    let inner: usize = dims[axis + 1..].iter().product();
    let len = dims[axis];
    let mut new_dims = dims;
    new_dims[axis] = out;
    let mut result = vec![Complex32::new(0.0, 0.0); outer * out * inner];
    if result.is_empty() {
        return (result, new_dims);
    }
    let fft = match direction {
        Direction::Forward => FftPlanner::new().plan_fft_forward(plan),
        Direction::Inverse => FftPlanner::new().plan_fft_inverse(plan),
    };
    result
        .par_chunks_mut(out * inner)
        .enumerate()
        .for_each_init(
            || vec![Complex32::new(0.0, 0.0); plan],
            |line, (o, chunk)| {
                let src = &data[o * len * inner..(o + 1) * len * inner];
                for i in 0..inner {
                    line.fill(Complex32::new(0.0, 0.0));
                    for (a, l) in line.iter_mut().take(len).enumerate() {
                        *l = src[a * inner + i];
                    }
                    fft.process(line);
                    for q in 0..out {
                        let v = match direction {
                            Direction::Inverse => line.get(q).copied(),
                            Direction::Forward => {
                                let f = signed(q, out);
                                (f.unsigned_abs() <= plan / 2 && !(f > 0 && 2 * f as usize == plan))
                                    .then(|| line[f.rem_euclid(plan as isize) as usize])
                            }
                        };
                        chunk[q * inner + i] = v.unwrap_or_default();
                    }
                }
            },
        );
    (result, new_dims)
}

/// The signed frequency of FFT index `q` of `n`.
pub fn signed(q: usize, n: usize) -> isize {
    if q < n.div_ceil(2) {
        q as isize
    } else {
        q as isize - n as isize
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn band_limited_padding_interpolates_a_tone() {
        // A tone along axis 1, sampled 8 times; forward with 16 outputs then inverse gives the
        // tone at twice the rate.
        let n = 8;
        let tone = |x: f64| {
            let p = std::f64::consts::TAU * 1.0 * x / n as f64;
            Complex32::new(p.cos() as f32, p.sin() as f32)
        };
        let data: Vec<Complex32> = (0..2 * n).map(|i| tone((i % n) as f64)).collect();
        let (f, d) = transform_axis(&data, [2, n, 1], 1, n, 16, Direction::Forward);
        let (t, d2) = transform_axis(&f, d, 1, 16, 16, Direction::Inverse);
        assert_eq!(d2, [2, 16, 1]);
        for q in 0..16 {
            let want = tone(q as f64 / 2.0) * n as f32;
            assert!(
                (t[16 + q] - want).norm() < 1e-3,
                "{q}: {} vs {want}",
                t[16 + q]
            );
        }
    }
}
