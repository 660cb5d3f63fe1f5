//! Anderson acceleration of a fixed-point iteration on rigid motions, as AA-ICP uses it (Pavlov,
//! Ovchinnikov, Derbyshev, Tsetserukou and Oseledets 2018; with the energy safeguard of Zhang,
//! Yao and Deng 2019, "Fast and robust iterative closest point").
//!
//! Point-to-point ICP is the fixed-point iteration `x_{k+1} = G(x_k)`: pair at pose `x_k`,
//! solve the pairs' rigid motion. It converges linearly, often slowly along a surface. With the
//! last `m` iterates `x_i` and their images `g_i = G(x_i)` (poses as 6-vectors, rotation vector
//! and translation), Anderson's step is `g_k - sum_j gamma_j (g_{j+1} - g_j)`, the `gamma` the
//! least-squares fit of the residual `f_k = g_k - x_k` by the residual differences
//! `f_{j+1} - f_j`: the combination of recent images that the linearised map says has the
//! smallest residual. The caller keeps a step only if it lowers the ICP energy, and otherwise
//! takes the plain step `g_k` and calls [`Anderson::reset`].

use fusemap_core::Pose;
use nalgebra::{DMatrix, DVector, Translation3, UnitQuaternion, Vector6};
use std::collections::VecDeque;

/// Iterates remembered.
pub const MEMORY: usize = 5;

/// The recent iterates and their images.
#[derive(Debug, Default)]
pub struct Anderson {
    /// Oldest first: each iterate with its image under the fixed-point map.
    pub history: VecDeque<(Vector6<f64>, Vector6<f64>)>,
}

/// A pose as a 6-vector: rotation vector (radians), then translation (metres).
pub fn to_vector(p: &Pose) -> Vector6<f64> {
    let w = p.rotation.scaled_axis();
    let t = p.translation.vector;
    Vector6::new(w.x, w.y, w.z, t.x, t.y, t.z)
}

pub fn to_pose(v: &Vector6<f64>) -> Pose {
    Pose::from_parts(
        Translation3::new(v[3], v[4], v[5]),
        UnitQuaternion::from_scaled_axis(v.fixed_rows::<3>(0).into_owned()),
    )
}

impl Anderson {
    /// The accelerated next pose from the iterate `x` and its image `g = G(x)`; `g` itself
    /// until two iterates are known, or when the fit is degenerate.
    pub fn step(&mut self, x: &Pose, g: &Pose) -> Pose {
        let (xv, gv) = (to_vector(x), to_vector(g));
        self.history.push_back((xv, gv));
        while self.history.len() > MEMORY + 1 {
            self.history.pop_front();
        }
        let n = self.history.len();
        if n < 2 {
            return *g;
        }
        let f = |i: usize| self.history[i].1 - self.history[i].0;
        let mut df = DMatrix::<f64>::zeros(6, n - 1);
        let mut dg = DMatrix::<f64>::zeros(6, n - 1);
        for j in 0..n - 1 {
            df.set_column(j, &(f(j + 1) - f(j)));
            dg.set_column(j, &(self.history[j + 1].1 - self.history[j].1));
        }
        let fk = DVector::from_column_slice(f(n - 1).as_slice());
        let Ok(gamma) = df.svd(true, true).solve(&fk, 1e-12) else {
            return *g;
        };
        let next = gv - Vector6::from_column_slice((dg * gamma).as_slice());
        if next.iter().all(|v| v.is_finite()) {
            to_pose(&next)
        } else {
            *g
        }
    }

    /// Forgets the history (after a rejected step).
    pub fn reset(&mut self) {
        self.history.clear();
    }
}
