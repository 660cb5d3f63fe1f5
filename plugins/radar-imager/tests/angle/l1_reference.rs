//! A reference solution of the LASSO of seed 003 eq 4,
//! `min_x 1/2 ||y - A x||^2 + epsilon ||x||_1` over complex `x`, by the interior-point conic
//! solver clarabel, to check AMP against.
//!
//! With `x = u + j w` and `A = A_r + j A_i`, the residual is the real system
//! `[A_r -A_i; A_i A_r] [u; w] - [Re y; Im y]`; `|x_n|` is bounded by an epigraph variable `t_n`
//! with `(t_n, u_n, w_n)` in a second-order cone, and the objective becomes
//! `1/2 z' (B' B) z - (B' y)' z + epsilon sum t`.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use fusemap_core::{CoreError, Result};
use num_complex::Complex64;

/// Solves the LASSO for the dense complex matrix `a` (`m x n`, row-major).
pub fn lasso(
    a: &[Complex64],
    m: usize,
    n: usize,
    y: &[Complex64],
    epsilon: f64,
) -> Result<Vec<Complex64>> {
    if a.len() != m * n || y.len() != m || epsilon.is_nan() || epsilon < 0.0 {
        return Err(CoreError::invalid(
            "lasso",
            "matrix, measurement or epsilon of the wrong size or sign",
        ));
    }
    // B (2m x 2n), column-major access through a closure.
    let b = |r: usize, c: usize| -> f64 {
        let (rr, ri) = (r % m, r >= m);
        let (cc, ci) = (c % n, c >= n);
        let v = a[rr * n + cc];
        match (ri, ci) {
            (false, false) | (true, true) => v.re,
            (false, true) => -v.im,
            (true, false) => v.im,
        }
    };
    let yr: Vec<f64> = y
        .iter()
        .map(|v| v.re)
        .chain(y.iter().map(|v| v.im))
        .collect();
    let nz = 3 * n;
    // P = B'B in the upper triangle of the first 2n variables.
    let mut colptr = vec![0usize];
    let (mut rowval, mut nzval) = (Vec::new(), Vec::new());
    for c in 0..nz {
        if c < 2 * n {
            for r in 0..=c {
                let v: f64 = (0..2 * m).map(|k| b(k, r) * b(k, c)).sum();
                if v != 0.0 {
                    rowval.push(r);
                    nzval.push(v);
                }
            }
        }
        colptr.push(rowval.len());
    }
    let p = CscMatrix::new(nz, nz, colptr, rowval, nzval);
    let mut q: Vec<f64> = (0..2 * n)
        .map(|c| -(0..2 * m).map(|k| b(k, c) * yr[k]).sum::<f64>())
        .collect();
    q.extend(std::iter::repeat_n(epsilon, n));
    // Cones: for each n, s = (t_n, u_n, w_n) = -G z with G rows selecting -t, -u, -w.
    let mut entries: Vec<(usize, usize)> = Vec::new(); // (row, col), value -1
    for i in 0..n {
        entries.push((3 * i, 2 * n + i));
        entries.push((3 * i + 1, i));
        entries.push((3 * i + 2, n + i));
    }
    entries.sort_by_key(|&(r, c)| (c, r));
    let mut colptr = vec![0usize; nz + 1];
    for &(_, c) in &entries {
        colptr[c + 1] += 1;
    }
    for c in 0..nz {
        colptr[c + 1] += colptr[c];
    }
    let g = CscMatrix::new(
        3 * n,
        nz,
        colptr,
        entries.iter().map(|e| e.0).collect(),
        vec![-1.0; entries.len()],
    );
    let h = vec![0.0; 3 * n];
    let cones: Vec<SupportedConeT<f64>> = (0..n)
        .map(|_| SupportedConeT::SecondOrderConeT(3))
        .collect();
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_gap_abs(1e-10)
        .tol_gap_rel(1e-10)
        .tol_feas(1e-10)
        .build()
        .map_err(|e| CoreError::invalid("clarabel", format!("{e:?}")))?;
    let mut solver = DefaultSolver::new(&p, &q, &g, &h, &cones, settings)
        .map_err(|e| CoreError::invalid("clarabel", format!("{e:?}")))?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {}
        s => {
            return Err(CoreError::invalid(
                "clarabel",
                format!("solver ended with {s:?}"),
            ));
        }
    }
    let z = &solver.solution.x;
    Ok((0..n).map(|i| Complex64::new(z[i], z[n + i])).collect())
}
