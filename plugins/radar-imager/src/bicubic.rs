//! Bicubic interpolation of a 2D intensity array and sub-bin peak search (seed 000 eqs 6-7).

use crate::interp::keys_weights;

/// Value of the row-major `rows x cols` array `f` at fractional `(r, c)`, edges repeated.
pub fn bicubic(f: &[f32], rows: usize, cols: usize, r: f64, c: f64) -> f64 {
    let (ri, ci) = (r.floor() as isize, c.floor() as isize);
    let (wr, wc) = (keys_weights(r - ri as f64), keys_weights(c - ci as f64));
    let mut acc = 0.0;
    for (dr, wr) in (-1..=2).zip(wr) {
        let rr = (ri + dr).clamp(0, rows as isize - 1) as usize;
        for (dc, wc) in (-1..=2).zip(wc) {
            let cc = (ci + dc).clamp(0, cols as isize - 1) as usize;
            acc += wr * wc * f64::from(f[rr * cols + cc]);
        }
    }
    acc
}

/// The maximum of the bicubic surface within one bin of the sample `(r, c)`, searched on a
/// 1/64-bin lattice: returns the fractional `(row, col)`.
pub fn refine_peak(f: &[f32], rows: usize, cols: usize, r: usize, c: usize) -> (f64, f64) {
    let mut best = (r as f64, c as f64, f64::MIN);
    let steps = 64;
    for i in -steps..=steps {
        for j in -steps..=steps {
            let (rr, cc) = (
                r as f64 + i as f64 / steps as f64,
                c as f64 + j as f64 / steps as f64,
            );
            let v = bicubic(f, rows, cols, rr, cc);
            if v > best.2 {
                best = (rr, cc, v);
            }
        }
    }
    (best.0, best.1)
}
