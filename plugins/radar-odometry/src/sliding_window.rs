//! `doppler-window`: radar odometry that fuses each scan's Doppler ego-motion with
//! scan-to-map matching onto a local map of keyframes, in a sliding-window least squares
//! (in the spirit of KISS-ICP's and CFEAR's local maps, with the Doppler in place of their
//! constant-velocity model).
//!
//! The unknowns are the world poses `X_j = (t_j, theta_j)` of the last `frames` scans; the
//! pose before the window is fixed. Two kinds of residual, each whitened by its standard
//! deviation:
//!
//! - **Doppler**, between consecutive scans: with `Z_j = exp(dt (v, w))` the motion the two
//!   scans' mean Doppler twist predicts ([`crate::twist::se2_exp`]), `E = Z_j^-1 X_{j-1}^-1
//!   X_j` and `r = (t_E, theta_E)`, of standard deviation `dt sqrt(Sigma_v + q^2)` per
//!   component (`Sigma_v` the ego-motion fit's covariance, `q` a floor for what the fit does
//!   not see: the twist changing within the step, a mount's small yaw error, side slip);
//!   a scan without an ego-motion takes its neighbour's with a loose `q`; where the Doppler
//!   gives no yaw rate (one radar at the origin), the heading change is held at none within
//!   `unobserved_turn_rad` a step, the other methods' prior.
//! - **Scan to map**, for every static point `p_i` of a window scan: `r = X_j p_i - m_i` with
//!   `m_i` the nearest map point within `gate_m` and information `(C_m + sigma_i^2 I)^-1`:
//!   `C_m` the covariance of `m_i`'s `neighbours` nearest map points when it joined the map
//!   (point to distribution: a line of guard-rail returns holds a point across the rail,
//!   hardly along it; zero with fewer than three, plain point to point), `sigma_i =
//!   sqrt(sigma_0^2 + (rho_i sigma_az)^2)` (`rho_i` its range: the radar's cross-range error
//!   grows with it); weighted by Cauchy's kernel `1 / (1 + r^T Omega r / c^2)` (`c = 2`)
//!   against points that have no true partner. No yaw rate (one radar at the origin) counts
//!   as a yaw rate of 0 within the floor.
//!
//! Gauss-Newton on the `3 frames` unknowns (analytic Jacobians, the nearest map points found
//! again at each iteration) minimises their sum. When a scan leaves the window its pose is
//! final; if it lies over `keyframe_distance_m` or `keyframe_angle_rad` from the last
//! keyframe, its static points join the map, which keeps the last `keyframes` keyframes.
//! The trajectory is the poses as they leave the window: a fixed-lag smoother, `frames - 1`
//! scans behind the newest.

use crate::frames::{Detection, Frame};
use crate::nearest_memory::{Memory, nearest_within};
use crate::odometry::{FrameReport, step_seconds};
use crate::twist::se2_exp;
use fusemap_core::{CoreError, Result};
use kiddo::{ImmutableKdTree, SquaredEuclidean};
use nalgebra::{DMatrix, DVector, Isometry2, Matrix2, Matrix3, Point2, Vector2, Vector3};
use rayon::prelude::*;
use std::collections::VecDeque;

/// The `doppler-window` settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindowSettings {
    /// Scans whose poses are estimated together.
    pub frames: usize,
    /// Keyframes in the local map.
    pub keyframes: usize,
    /// A scan leaving the window this far (metres) or this much turned (radians) from the
    /// last keyframe becomes one.
    pub keyframe_distance_m: f64,
    pub keyframe_angle_rad: f64,
    /// A point's position noise: `sigma_0` (metres) and the cross-range part per metre of
    /// range (radians).
    pub point_sigma_m: f64,
    pub azimuth_sigma_rad: f64,
    /// Farthest a point pairs with a map point, metres.
    pub gate_m: f64,
    /// Floors of the Doppler twist's standard deviation: velocity along and across the
    /// platform (m/s), yaw rate (rad/s).
    pub velocity_floor_mps: f64,
    pub lateral_floor_mps: f64,
    pub yaw_rate_floor_radps: f64,
    /// The same for a scan whose ego-motion failed (it takes its neighbour's).
    pub missing_velocity_mps: f64,
    pub missing_yaw_rate_radps: f64,
    /// The heading change's standard deviation per step where the Doppler gives no yaw rate
    /// (radians): the no-turn prior of the other methods (`OdometrySettings::prior_sigma`).
    pub unobserved_turn_rad: f64,
    /// Gauss-Newton iterations per scan.
    pub iterations: usize,
    /// Map neighbours whose spread shapes a map point's residual (point to distribution);
    /// 1 or 0 for plain point to point.
    pub neighbours: usize,
}

impl Default for WindowSettings {
    fn default() -> Self {
        WindowSettings {
            frames: 5,
            keyframes: 15,
            keyframe_distance_m: 2.0,
            keyframe_angle_rad: 0.03,
            point_sigma_m: 0.2,
            azimuth_sigma_rad: 0.01,
            gate_m: 1.0,
            velocity_floor_mps: 0.01,
            lateral_floor_mps: 0.1,
            yaw_rate_floor_radps: 0.05,
            missing_velocity_mps: 1.0,
            missing_yaw_rate_radps: 0.2,
            unobserved_turn_rad: 0.002,
            iterations: 6,
            neighbours: 6,
        }
    }
}

/// A window scan's static points in its body frame, with their standard deviations.
struct Scan {
    points: Vec<Point2<f64>>,
    sigma: Vec<f64>,
}

impl Scan {
    fn of(detections: &[Detection], s: &WindowSettings) -> Scan {
        Scan {
            points: detections.iter().map(|d| d.position.xy()).collect(),
            sigma: detections
                .iter()
                .map(|d| {
                    let range = (d.position - d.sensor).xy().norm();
                    s.point_sigma_m.hypot(range * s.azimuth_sigma_rad)
                })
                .collect(),
        }
    }
}

/// The Doppler factor into a scan: the predicted motion and its standard deviations
/// (x, y, heading).
#[derive(Clone, Copy)]
struct Step {
    motion: Isometry2<f64>,
    sigma: Vector3<f64>,
}

/// The Doppler factors into each scan (none into the first); an error when the frames are
/// not in time order.
fn doppler_steps(
    frames: &[Frame],
    reports: &[FrameReport],
    s: &WindowSettings,
) -> Result<Vec<Step>> {
    let mut last = (Vector3::zeros(), 0.0);
    let mut out = vec![Step {
        motion: Isometry2::identity(),
        sigma: Vector3::repeat(1.0),
    }];
    for k in 1..frames.len() {
        let dt = step_seconds(frames, k)?;
        let twist = |r: &FrameReport| {
            r.velocity.map(|v| {
                let c = r.covariance.unwrap_or_default();
                (v, r.yaw_rate.unwrap_or(0.0), c)
            })
        };
        let (a, b) = (twist(&reports[k - 1]), twist(&reports[k]));
        let floor = |missing: bool| {
            if missing {
                (
                    s.missing_velocity_mps,
                    s.missing_velocity_mps,
                    s.missing_yaw_rate_radps,
                )
            } else {
                (
                    s.velocity_floor_mps,
                    s.lateral_floor_mps,
                    s.yaw_rate_floor_radps,
                )
            }
        };
        let ((v, w, c), missing) = match (a, b) {
            (Some(x), Some(y)) => (
                (0.5 * (x.0 + y.0), 0.5 * (x.1 + y.1), (x.2 + y.2) / 4.0),
                false,
            ),
            (Some(x), None) | (None, Some(x)) => (x, true),
            (None, None) => ((last.0, last.1, Default::default()), true),
        };
        last = (v, w);
        let (fv, fl, fw) = floor(missing);
        let sigma = Vector3::new(
            dt * (c[(0, 0)] + fv * fv).sqrt(),
            dt * (c[(1, 1)] + fl * fl).sqrt(),
            if reports[k].yaw_rate.is_none() && reports[k - 1].yaw_rate.is_none() {
                // No yaw rate from the Doppler (one radar at the origin): the prior says no
                // turn, as the other methods' priors do.
                s.unobserved_turn_rad
            } else {
                dt * (c[(2, 2)] + fw * fw).sqrt()
            },
        );
        out.push(Step {
            motion: se2_exp(v.xy(), w, dt),
            sigma,
        });
    }
    Ok(out)
}

/// The local map: the keyframes' points in world coordinates, each with the covariance of
/// its neighbourhood in the map when it joined (a line of guard-rail returns spreads along
/// the rail), and a tree over them.
struct LocalMap {
    keyframes: VecDeque<Vec<(Point2<f64>, Matrix2<f64>)>>,
    points: Vec<(Point2<f64>, Matrix2<f64>)>,
    tree: Option<ImmutableKdTree<f64, 2>>,
    last_key: Option<Isometry2<f64>>,
}

impl LocalMap {
    fn new() -> LocalMap {
        LocalMap {
            keyframes: VecDeque::new(),
            points: Vec::new(),
            tree: None,
            last_key: None,
        }
    }

    /// Adds `scan` placed at `pose` when it lies far enough from the last keyframe.
    fn offer(&mut self, scan: &Scan, pose: Isometry2<f64>, s: &WindowSettings) -> Result<()> {
        let far = self.last_key.is_none_or(|k| {
            let d = k.inverse() * pose;
            d.translation.vector.norm() >= s.keyframe_distance_m
                || d.rotation.angle().abs() >= s.keyframe_angle_rad
        });
        if !far || scan.points.is_empty() {
            return Ok(());
        }
        self.last_key = Some(pose);
        let placed: Vec<Point2<f64>> = scan.points.iter().map(|p| pose * p).collect();
        self.keyframes
            .push_back(placed.iter().map(|p| (*p, Matrix2::zeros())).collect());
        while self.keyframes.len() > s.keyframes.max(1) {
            self.keyframes.pop_front();
        }
        self.rebuild()?;
        // The new points' neighbourhoods, in the map they joined.
        if s.neighbours > 1 {
            let covs: Vec<Matrix2<f64>> = placed.iter().map(|p| self.spread(*p, s)).collect();
            if let Some(last) = self.keyframes.back_mut() {
                for (slot, c) in last.iter_mut().zip(covs) {
                    slot.1 = c;
                }
            }
            self.points = self.keyframes.iter().flatten().copied().collect();
        }
        Ok(())
    }

    fn rebuild(&mut self) -> Result<()> {
        self.points = self.keyframes.iter().flatten().copied().collect();
        let xy: Vec<[f64; 2]> = self.points.iter().map(|(p, _)| [p.x, p.y]).collect();
        self.tree = Some(
            ImmutableKdTree::<f64, 2>::new_from_slice(&xy)
                .map_err(|e| CoreError::invalid("doppler-window", format!("map index: {e}")))?,
        );
        Ok(())
    }

    /// The covariance of the map points among the `neighbours` nearest `p` within the gate.
    fn spread(&self, p: Point2<f64>, s: &WindowSettings) -> Matrix2<f64> {
        let Some(tree) = &self.tree else {
            return Matrix2::zeros();
        };
        let k =
            std::num::NonZero::new(s.neighbours.max(1)).unwrap_or(std::num::NonZero::<usize>::MIN);
        let near: Vec<Point2<f64>> = tree
            .query(&[p.x, p.y])
            .nearest_n::<SquaredEuclidean<f64>>(k)
            .execute()
            .into_iter()
            .filter(|n| n.distance <= s.gate_m * s.gate_m)
            .map(|n| self.points[n.item as usize].0)
            .collect();
        if near.len() < 3 {
            return Matrix2::zeros();
        }
        let m = near.iter().map(|q| q.coords).sum::<Vector2<f64>>() / near.len() as f64;
        near.iter().fold(Matrix2::zeros(), |c, q| {
            let d = q.coords - m;
            c + d * d.transpose()
        }) / near.len() as f64
    }

    /// The nearest map point to `q` within `gate`, with its neighbourhood's covariance
    /// (`memory`: this point's last answer, [`crate::nearest_memory`]).
    fn nearest(
        &self,
        q: Point2<f64>,
        gate: f64,
        memory: &mut Option<Memory<2>>,
    ) -> Option<(Point2<f64>, Matrix2<f64>)> {
        let tree = self.tree.as_ref()?;
        let at = |i: usize| self.points[i].0;
        let (i, _) = nearest_within(tree, self.points.len(), at, &q, gate, memory)?;
        Some(self.points[i])
    }
}

/// The 2-D rotation derivative `S = [[0, -1], [1, 0]]` applied to `v`.
fn perp(v: Vector2<f64>) -> Vector2<f64> {
    Vector2::new(-v.y, v.x)
}

/// Adds the whitened residual `r` with Jacobian blocks `(column, J)` to the normal equations.
fn accumulate(
    h: &mut DMatrix<f64>,
    g: &mut DVector<f64>,
    r: &Vector3<f64>,
    blocks: &[(usize, Matrix3<f64>)],
) {
    for (ca, ja) in blocks {
        for (cb, jb) in blocks {
            let mut view = h.fixed_view_mut::<3, 3>(*ca, *cb);
            view += ja.transpose() * jb;
        }
        let mut view = g.fixed_rows_mut::<3>(*ca);
        view += ja.transpose() * r;
    }
}

/// The normal-equation terms of `scan` placed at `x` against the map: each point's
/// whitened, Cauchy-weighted residual to its nearest map point within the gate, and how many
/// paired.
fn scan_to_map(
    scan: &Scan,
    x: Isometry2<f64>,
    map: &LocalMap,
    s: &WindowSettings,
    memory: &mut [Option<Memory<2>>],
) -> (Matrix3<f64>, Vector3<f64>, usize) {
    let mut hj = Matrix3::<f64>::zeros();
    let mut gj = Vector3::<f64>::zeros();
    let mut count = 0;
    for ((p, sigma), known) in scan.points.iter().zip(&scan.sigma).zip(memory) {
        let q = x * p;
        let Some((m, spread)) = map.nearest(q, s.gate_m, known) else {
            continue;
        };
        // Point to distribution: the residual's information is (C_m + sigma^2 I)^-1, so a
        // point on a line of map returns is held across the line, hardly along it.
        let Some(info) = (spread + Matrix2::identity() * (sigma * sigma)).try_inverse() else {
            continue;
        };
        let d = q - m;
        let weight = 1.0 / (1.0 + d.dot(&(info * d)) / 4.0);
        // d(q)/d(tx, ty, theta) = [I | S R p].
        let turn = perp(x.rotation * p.coords);
        let mut jac = nalgebra::Matrix2x3::zeros();
        jac[(0, 0)] = 1.0;
        jac[(1, 1)] = 1.0;
        jac[(0, 2)] = turn.x;
        jac[(1, 2)] = turn.y;
        hj += jac.transpose() * info * jac * weight;
        gj += jac.transpose() * info * d * weight;
        count += 1;
    }
    (hj, gj, count)
}

/// One window's Gauss-Newton: `poses[base..]` move, `poses[base - 1]` (when there is one)
/// stays. Returns the map pairs of each window scan at the last iteration.
fn optimise(
    poses: &mut [Isometry2<f64>],
    base: usize,
    scans: &[Scan],
    steps: &[Step],
    map: &LocalMap,
    s: &WindowSettings,
) -> Result<Vec<usize>> {
    let n = poses.len() - base;
    let mut pairs = vec![0; n];
    // Each window point's last nearest map point, reused while it still decides.
    let mut memory: Vec<Vec<Option<Memory<2>>>> = scans[base..poses.len()]
        .iter()
        .map(|scan| vec![None; scan.points.len()])
        .collect();
    for _ in 0..s.iterations.max(1) {
        let mut h = DMatrix::<f64>::zeros(3 * n, 3 * n);
        let mut g = DVector::<f64>::zeros(3 * n);
        // Scan-to-map factors of each window scan, the scans in parallel.
        let map_terms: Vec<(Matrix3<f64>, Vector3<f64>, usize)> = (base..poses.len())
            .into_par_iter()
            .zip(memory.par_iter_mut())
            .map(|(j, known)| scan_to_map(&scans[j], poses[j], map, s, known))
            .collect();
        for (w, j) in (base..poses.len()).enumerate() {
            // Doppler factor into scan j (none into the very first scan).
            if j > 0 {
                let (a, b) = (poses[j - 1], poses[j]);
                let z = steps[j].motion;
                let rz = z.rotation.inverse().to_rotation_matrix();
                let ra = a.rotation.inverse().to_rotation_matrix();
                let dtab = b.translation.vector - a.translation.vector;
                let e = z.inverse() * (a.inverse() * b);
                let sig = steps[j].sigma;
                let r = Vector3::new(
                    e.translation.x / sig.x,
                    e.translation.y / sig.y,
                    e.rotation.angle() / sig.z,
                );
                let whiten = Matrix3::from_diagonal(&sig.map(|v| 1.0 / v));
                let rot = rz.matrix() * ra.matrix();
                let mut jb = Matrix3::zeros();
                jb.fixed_view_mut::<2, 2>(0, 0).copy_from(&rot);
                jb[(2, 2)] = 1.0;
                let mut blocks = vec![(3 * w, whiten * jb)];
                if j > base {
                    let mut ja = Matrix3::zeros();
                    ja.fixed_view_mut::<2, 2>(0, 0).copy_from(&(-rot));
                    let dth = -(rz.matrix() * perp(ra.matrix() * dtab));
                    ja[(0, 2)] = dth.x;
                    ja[(1, 2)] = dth.y;
                    ja[(2, 2)] = -1.0;
                    blocks.push((3 * (w - 1), whiten * ja));
                }
                accumulate(&mut h, &mut g, &r, &blocks);
            }
            let (hj, gj, count) = &map_terms[w];
            pairs[w] = *count;
            let mut view = h.fixed_view_mut::<3, 3>(3 * w, 3 * w);
            view += *hj;
            let mut gv = g.fixed_rows_mut::<3>(3 * w);
            gv += *gj;
        }
        for i in 0..3 * n {
            h[(i, i)] += 1e-9;
        }
        let delta = h.cholesky().map(|c| c.solve(&(-&g))).ok_or_else(|| {
            CoreError::invalid("doppler-window", "the normal equations are singular")
        })?;
        if !delta.iter().all(|d| d.is_finite()) {
            return Err(CoreError::invalid(
                "doppler-window",
                "the step is not finite",
            ));
        }
        for w in 0..n {
            let p = &mut poses[base + w];
            *p = Isometry2::new(
                p.translation.vector + Vector2::new(delta[3 * w], delta[3 * w + 1]),
                p.rotation.angle() + delta[3 * w + 2],
            );
        }
        // Converged: under 0.1 mm and 0.01 mrad a pose.
        if delta.amax() < 1e-4 {
            break;
        }
    }
    Ok(pairs)
}

/// The `doppler-window` poses of `frames` (world = the first scan's frame), from their static,
/// motion-compensated detections and the Doppler in `reports`; the number of map pairs each
/// scan had goes into its report's `matches`.
pub fn sliding_window(
    frames: &[Frame],
    detections: &[Vec<Detection>],
    reports: &mut [FrameReport],
    s: &WindowSettings,
) -> Result<Vec<Isometry2<f64>>> {
    let steps = doppler_steps(frames, reports, s)?;
    let scans: Vec<Scan> = detections.iter().map(|d| Scan::of(d, s)).collect();
    let mut map = LocalMap::new();
    let mut poses: Vec<Isometry2<f64>> = vec![Isometry2::identity()];
    map.offer(&scans[0], poses[0], s)?;
    let size = s.frames.max(1);
    for k in 1..frames.len() {
        let predicted = poses[k - 1] * steps[k].motion;
        poses.push(predicted);
        let base = (k + 1).saturating_sub(size).max(1);
        let pairs = optimise(&mut poses, base, &scans, &steps, &map, s)?;
        reports[k].matches = pairs[pairs.len() - 1];
        // The oldest scan of this window leaves it with the next scan: its pose is final,
        // and it may join the map.
        if k + 1 > size {
            let leaving = k + 1 - size;
            map.offer(&scans[leaving], poses[leaving], s)?;
        }
    }
    Ok(poses)
}
