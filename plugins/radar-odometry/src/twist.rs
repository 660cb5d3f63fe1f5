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

#[cfg(test)]
mod tests {
    use super::*;

    /// A quarter circle of radius 2 m at 1 m/s ends at (2, 2), turned 90 deg; going back
    /// undoes it; no turn is a straight line.
    #[test]
    fn an_arc_ends_where_the_circle_does() {
        let w = 0.5;
        let dt = std::f64::consts::FRAC_PI_2 / w;
        let m = se2_exp(Vector2::new(1.0, 0.0), w, dt);
        assert!((m.translation.vector - Vector2::new(2.0, 2.0)).norm() < 1e-12);
        assert!((m.rotation.angle() - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        let back = m * se2_exp(Vector2::new(1.0, 0.0), w, -dt);
        assert!(back.translation.vector.norm() < 1e-12 && back.rotation.angle().abs() < 1e-12);
        let line = se2_exp(Vector2::new(1.0, 0.5), 0.0, 2.0);
        assert!((line.translation.vector - Vector2::new(2.0, 1.0)).norm() < 1e-12);
    }
}
