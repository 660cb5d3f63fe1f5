//! Constant planar motion: a body moving at velocity `v` (its own frame) and turning at `w`
//! for `dt` seconds moves by the SE(2) exponential of the twist `(v dt, w dt)`:
//!
//! `theta = w dt`, `t = V(theta) v dt` with `V = [[sin theta, -(1 - cos theta)],
//! [1 - cos theta, sin theta]] / theta` (the identity as `theta -> 0`),
//!
//! exact for a constant twist (an arc), where `v dt` rotated by nothing would cut the chord.

use nalgebra::{Isometry2, Vector2};

/// The motion of a body moving at `v` (m/s, its own frame) and turning at `w` (rad/s) for
/// `dt` seconds (negative `dt` goes back in time).
pub fn se2_exp(v: Vector2<f64>, w: f64, dt: f64) -> Isometry2<f64> {
    let theta = w * dt;
    let (a, b) = if theta.abs() < 1e-9 {
        (1.0 - theta * theta / 6.0, theta / 2.0)
    } else {
        (theta.sin() / theta, (1.0 - theta.cos()) / theta)
    };
    let d = v * dt;
    Isometry2::new(Vector2::new(a * d.x - b * d.y, b * d.x + a * d.y), theta)
}
