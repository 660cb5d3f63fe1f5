//! Branch-free `f32` sine and cosine of a phase in turns, written so loops over arrays of
//! phases vectorise (the back-projection inner loop evaluates one per voxel and channel).

/// `(sin 2 pi t, cos 2 pi t)` for any finite `t`, absolute error below 4e-6.
///
/// The phase is reduced to `[-1/2, 1/2]` turns, folded into `[-1/4, 1/4]` (where
/// `sin(pi - x) = sin x`, `cos(pi - x) = -cos x`), and the Taylor series to degree 9 / 10 is
/// evaluated there.
#[inline(always)]
pub fn sincos_turns(t: f32) -> (f32, f32) {
    let t = t - t.round();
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

#[cfg(test)]
mod tests {
    #[test]
    fn matches_the_library_functions() {
        for i in -2000..2000 {
            let t = i as f32 * 0.001_37 + 123.0;
            let (s, c) = super::sincos_turns(t);
            let x = std::f64::consts::TAU * (t as f64);
            assert!((s as f64 - x.sin()).abs() < 4e-6 && (c as f64 - x.cos()).abs() < 4e-6);
        }
    }
}
