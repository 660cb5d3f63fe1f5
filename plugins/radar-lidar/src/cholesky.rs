//! The Cholesky factor `M = L L^T` of a symmetric positive definite matrix, with the forward
//! solves `L^-1 C` of extra right-hand sides done inside the factorisation, and the backward
//! solve with `L^T`, on column-major slices (nalgebra's `DMatrix` storage), for the spline's
//! system (`tps.rs`).
//!
//! nalgebra's `Cholesky` runs the same column algorithm, but is compiled for the baseline
//! instruction set wherever it is called from and updates a column with one earlier column at
//! a time. Here column `j` takes eight earlier columns per pass, every inner loop runs over
//! contiguous slices, and both functions are also compiled for AVX2 with FMA and chosen at run
//! time (`simd_dispatch!`): together about 2.5x faster on the spline's 74 x 74 systems.

/// Factors the `n x n` matrix `M` held, with any extra rows `C^T` below it, in the
/// column-major `ld x n` slice `a` (`ld >= n` rows). Afterwards the lower triangle of the top
/// `n` rows is `L` and the extra rows are `(L^-1 C)^T`: they are the bordered matrix
/// `[M C; C^T *]`'s factor below `L`, which the same column operations produce. Column `j` is
/// `(a_j - sum_k l_jk l_k) / l_jj` over the rows from `j` on (left-looking), taking eight
/// earlier columns per pass so each load and store of column `j` carries eight multiply-adds.
/// Reads only the lower triangle of `M`. `false` when a pivot is not positive (`M` is not
/// positive definite).
pub fn factor(a: &mut [f64], ld: usize, n: usize) -> bool {
    assert!(
        ld >= n && a.len() == ld * n,
        "factor: an ld x n matrix, ld >= n"
    );
    simd_dispatch!((a: &mut [f64], ld: usize, n: usize) -> bool {
        for j in 0..n {
            let (done, rest) = a.split_at_mut(j * ld);
            let col = &mut rest[j..ld];
            let len = col.len();
            let part = |k: usize| (done[k * ld + j], &done[k * ld + j..k * ld + j + len]);
            let mut k = 0;
            while k + 8 <= j {
                let [(f0, c0), (f1, c1), (f2, c2), (f3, c3), (f4, c4), (f5, c5), (f6, c6), (f7, c7)] =
                    [0, 1, 2, 3, 4, 5, 6, 7].map(|q| part(k + q));
                for i in 0..len {
                    col[i] -= (f0 * c0[i] + f1 * c1[i] + f2 * c2[i] + f3 * c3[i])
                        + (f4 * c4[i] + f5 * c5[i] + f6 * c6[i] + f7 * c7[i]);
                }
                k += 8;
            }
            for k in k..j {
                let (f, c) = part(k);
                for (t, s) in col.iter_mut().zip(c) {
                    *t -= f * s;
                }
            }
            let d = col[0];
            if !(d > 0.0 && d.is_finite()) {
                return false;
            }
            let d = d.sqrt();
            col[0] = d;
            let inv = 1.0 / d;
            col[1..].iter_mut().for_each(|v| *v *= inv);
        }
        true
    })
}

/// Solves `L^T w = z` in place, `L` the factor from [`factor`] in its `ld x n` slice.
pub fn solve_upper(l: &[f64], ld: usize, n: usize, z: &mut [f64]) {
    assert!(
        ld >= n && l.len() == ld * n && z.len() == n,
        "solve_upper: sizes"
    );
    simd_dispatch!((l: &[f64], ld: usize, n: usize, z: &mut [f64]) -> () {
        for (k, col) in l.chunks_exact(ld).enumerate().rev() {
            let (below, known) = (&col[k + 1..n], &z[k + 1..]);
            // Four partial sums, so the dot product vectorises.
            let mut acc = [0.0; 4];
            let (c4, k4) = (below.chunks_exact(4), known.chunks_exact(4));
            let rest: f64 = c4.remainder().iter().zip(k4.remainder()).map(|(a, b)| a * b).sum();
            for (a, b) in c4.zip(k4) {
                for i in 0..4 {
                    acc[i] += a[i] * b[i];
                }
            }
            z[k] = (z[k] - (acc[0] + acc[1]) - (acc[2] + acc[3]) - rest) / col[k];
        }
    })
}
