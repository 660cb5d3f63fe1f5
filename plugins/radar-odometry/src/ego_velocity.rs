//! The platform's own motion from the Doppler of one scan (seed 003 eq 8, extended to a rig of
//! radars): a static point seen along the unit line of sight `u_i` by a radar at `s_i` on a
//! platform moving at `v` and turning at `w` (about z) has the range rate
//!
//! `v_r,i = -u_i . (v + w z x s_i) = -(u_x v_x + u_y v_y + u_z v_z) - w (u_y s_x - u_x s_y)`,
//!
//! linear in `(v_x, v_y, v_z, w)`, so the static points of a scan give the motion by least
//! squares. The yaw rate is seen only through the lever arms: several radars (or one off
//! the platform's origin, with the non-holonomic constraint) make it observable; one radar at
//! the origin does not, and the fit then leaves it out. The non-holonomic constraint says
//! `v_y = 0` (no side slip at the platform's origin, a car's rear axle): held exactly when
//! `side_slip_mps` is 0, else as one more row of the least squares, `0 = v_y` of standard
//! deviation `side_slip_mps` (a car's slip angle of a few tenths of a degree is 0.05-0.1 m/s
//! at 15 m/s). The two ways of seeing the yaw rate (the radars' lateral velocity over the
//! lever arm, and the left and right radars' along-track velocities differing by `2 w y`)
//! carry different mount errors, and the soft constraint weighs both. Planar mode holds
//! `v_z = 0` (a ground vehicle).
//!
//! Moving people, vehicles, multipath ghosts and clutter do not obey the model: RANSAC over
//! minimal samples finds the largest consistent set within `threshold_mps`; the noise scale
//! is then estimated from that set (`1.4826 MAD`), the static set widened to three times it
//! where the sensor is noisier than the threshold (at most `max_threshold_mps`), and an
//! M-estimator (Cauchy weights `1 / (1 + (r / 2.385 sigma)^2)`, iteratively reweighted least
//! squares) gives the motion and its covariance `sigma^2 (A^T W A)^-1`.

use crate::frames::Detection;
use fusemap_core::{CoreError, Result};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use rand::SeedableRng;
use rand::rngs::StdRng;
use rand::seq::index::sample;

/// How the ego-motion is estimated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EgoSettings {
    /// RANSAC's consensus threshold on the range-rate residual, m/s.
    pub threshold_mps: f64,
    /// The most the static threshold may widen to from the scan's own noise, m/s.
    pub max_threshold_mps: f64,
    pub iterations: usize,
    /// Hold the vertical velocity at zero.
    pub planar: bool,
    /// Estimate the yaw rate from the radars' lever arms (planar only; left out when they do
    /// not make it observable).
    pub yaw_rate: bool,
    /// Hold the sideways velocity at the platform's origin at zero (no side slip).
    pub nonholonomic: bool,
    /// The constraint's standard deviation (m/s): 0 holds it exactly.
    pub side_slip_mps: f64,
    /// Fewest static points an estimate needs.
    pub min_static: usize,
    /// Least share of the frame's detections that must be static (a few random points always
    /// agree on some velocity).
    pub min_static_share: f64,
    pub seed: u64,
}

impl Default for EgoSettings {
    fn default() -> Self {
        EgoSettings {
            threshold_mps: 0.1,
            max_threshold_mps: 0.5,
            iterations: 100,
            planar: true,
            yaw_rate: true,
            nonholonomic: false,
            side_slip_mps: 0.1,
            min_static: 5,
            min_static_share: 0.3,
            seed: 1,
        }
    }
}

/// The estimate: the platform's velocity in its frame, its yaw rate when observable, which
/// detections are static, the RMS range-rate residual over them, the noise scale and the
/// covariance of `(v_x, v_y, w)` (zero rows for what was held or left out).
#[derive(Debug, Clone, PartialEq)]
pub struct EgoVelocity {
    pub velocity: Vector3<f64>,
    pub yaw_rate: Option<f64>,
    pub is_static: Vec<bool>,
    pub rms_mps: f64,
    /// The range-rate noise scale of the static points (1.4826 MAD), m/s.
    pub sigma_mps: f64,
    pub covariance: Matrix3<f64>,
}

/// The unknowns of the model, in order: which of `v_x, v_y, v_z, w` are estimated.
#[derive(Debug, Clone, Copy)]
struct Unknowns([bool; 4]);

impl Unknowns {
    fn of(s: &EgoSettings) -> Unknowns {
        Unknowns([true, !s.nonholonomic, !s.planar, s.planar && s.yaw_rate])
    }

    fn count(&self) -> usize {
        self.0.iter().filter(|x| **x).count()
    }

    /// The model's row for detection `d`: `v_r = row . x`.
    fn row(&self, d: &Detection) -> impl Iterator<Item = f64> {
        let (u, s) = (d.direction(), d.sensor);
        let full = [-u.x, -u.y, -u.z, -(u.y * s.x - u.x * s.y)];
        full.into_iter()
            .zip(self.0)
            .filter(|(_, on)| *on)
            .map(|(a, _)| a)
    }

    /// The estimate `x` as `(v, w)`.
    fn motion(&self, x: &DVector<f64>) -> (Vector3<f64>, Option<f64>) {
        let mut full = [0.0; 4];
        let mut it = x.iter();
        for (slot, on) in full.iter_mut().zip(self.0) {
            if on {
                *slot = *it.next().unwrap_or(&0.0);
            }
        }
        (
            Vector3::new(full[0], full[1], full[2]),
            self.0[3].then_some(full[3]),
        )
    }
}

/// The model's rows (`v_r = row . x`) and range rates of every detection, computed once,
/// and the soft constraint `0 = v_y` (the column of `v_y` and its standard deviation).
struct Model {
    rows: Vec<[f64; 4]>,
    b: Vec<f64>,
    k: usize,
    slip: Option<(usize, f64)>,
}

impl Model {
    fn of(d: &[Detection], u: Unknowns) -> Model {
        Model {
            rows: d
                .iter()
                .map(|x| {
                    let mut r = [0.0; 4];
                    for (slot, v) in r.iter_mut().zip(u.row(x)) {
                        *slot = v;
                    }
                    r
                })
                .collect(),
            b: d.iter().map(|x| x.radial_velocity).collect(),
            k: u.count(),
            slip: None,
        }
    }

    /// The design matrix of `ids` (weights `w` on the rows when given), with the soft
    /// constraint's row scaled to range rates of noise `sigma`.
    fn design(&self, ids: &[usize], w: Option<&[f64]>, sigma: f64) -> (DMatrix<f64>, DVector<f64>) {
        let extra = usize::from(self.slip.is_some());
        let mut a = DMatrix::zeros(ids.len() + extra, self.k);
        let mut b = DVector::zeros(ids.len() + extra);
        for (r, &i) in ids.iter().enumerate() {
            let sw = w.map_or(1.0, |w| w[r].sqrt());
            for c in 0..self.k {
                a[(r, c)] = self.rows[i][c] * sw;
            }
            b[r] = self.b[i] * sw;
        }
        if let Some((col, slip)) = self.slip {
            a[(ids.len(), col)] = sigma / slip;
        }
        (a, b)
    }

    /// Weighted least squares over `ids`; `None` when singular or not finite.
    fn solve(&self, ids: &[usize], w: Option<&[f64]>, sigma: f64) -> Option<DVector<f64>> {
        let (a, b) = self.design(ids, w, sigma);
        if !a.iter().chain(b.iter()).all(|v| v.is_finite()) {
            return None;
        }
        let svd = a.svd(true, true);
        let largest = svd.singular_values.max();
        if largest.is_nan() || largest <= 0.0 || svd.singular_values.min() < 1e-6 * largest {
            return None;
        }
        let x = svd.solve(&b, 1e-12).ok()?;
        x.iter().all(|c| c.is_finite()).then_some(x)
    }

    /// The residual `v_r - row . x` of detection `i`.
    fn residual(&self, i: usize, x: &DVector<f64>) -> f64 {
        let r = &self.rows[i];
        self.b[i] - (0..self.k).map(|c| r[c] * x[c]).sum::<f64>()
    }

    /// Whether `ids` together determine every unknown (the yaw rate needs lever arms across
    /// the lines of sight): the design's columns, scaled to unit length, have a smallest
    /// singular value over 1e-3.
    fn observable(&self, ids: &[usize]) -> bool {
        let (mut a, _) = self.design(ids, None, 1.0);
        for mut col in a.column_iter_mut() {
            let n = col.norm();
            if n < 1e-9 {
                return false;
            }
            col /= n;
        }
        a.singular_values().min() > 1e-3
    }
}

/// RANSAC over minimal samples of `usable`: the largest set within `threshold_mps` of one
/// motion, and the least squares on it. The draws stop once a better set is unlikely
/// (`log(1 - 0.999) / log(1 - share^k)` draws for the best share so far), at most
/// `iterations`.
fn consensus(
    model: &Model,
    usable: &[usize],
    s: &EgoSettings,
    stamp_ns: u64,
) -> Option<(Vec<usize>, DVector<f64>)> {
    let k = model.k;
    if usable.len() < k {
        return None;
    }
    let mut rng = StdRng::seed_from_u64(s.seed ^ stamp_ns);
    let mut best: Vec<usize> = Vec::new();
    let mut needed = s.iterations;
    let mut draw = 0;
    while draw < needed.min(s.iterations) {
        draw += 1;
        let pick: Vec<usize> = sample(&mut rng, usable.len(), k)
            .into_iter()
            .map(|i| usable[i])
            .collect();
        let Some(x) = model.solve(&pick, None, 1.0) else {
            continue;
        };
        let inliers: Vec<usize> = usable
            .iter()
            .copied()
            .filter(|&i| model.residual(i, &x).abs() < s.threshold_mps)
            .collect();
        if inliers.len() > best.len() {
            best = inliers;
            let share = best.len() as f64 / usable.len() as f64;
            let miss = 1.0 - share.powi(k as i32);
            if miss <= 0.0 {
                break;
            }
            needed = ((1.0f64 - 0.999).ln() / miss.ln()).ceil().max(1.0) as usize;
        }
    }
    let x = model.solve(&best, None, 1.0)?;
    Some((best, x))
}

fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The ego-motion of one scan. Fails, naming the frame by `stamp_ns`, when fewer than
/// `min_static` detections, or than `min_static_share` of them, agree on one motion (an
/// empty frame, or everything moving).
pub fn ego_velocity(d: &[Detection], s: &EgoSettings, stamp_ns: u64) -> Result<EgoVelocity> {
    let what = format!("frame {stamp_ns}");
    let usable: Vec<usize> = (0..d.len())
        .filter(|&i| d[i].has_direction() && d[i].radial_velocity.is_finite())
        .collect();
    let mut u = Unknowns::of(s);
    let need = s.min_static.max(u.count() + 1);
    if usable.len() < need {
        return Err(CoreError::invalid(
            what,
            format!(
                "{} detections with a line of sight, at least {need} needed for the ego-velocity",
                usable.len()
            ),
        ));
    }
    // The yaw rate is left out when the lever arms do not make it observable.
    let mut hard = Model::of(d, u);
    if u.0[3] && !hard.observable(&usable) {
        u.0[3] = false;
        hard = Model::of(d, u);
    }
    let (best, x_hard) = consensus(&hard, &usable, s, stamp_ns)
        .ok_or_else(|| CoreError::invalid(&what, "the fit is singular"))?;
    let (model, mut x) = (hard, x_hard);
    let need = need.max((s.min_static_share * d.len() as f64).ceil() as usize);
    if best.len() < need {
        return Err(CoreError::invalid(
            what,
            format!(
                "only {} of {} detections agree on one velocity (at least {need} needed): \
                 the frame may see only moving things",
                best.len(),
                d.len()
            ),
        ));
    }
    // The noise scale from the consensus, the static set widened to 3 sigma where the
    // sensor is noisier than the threshold, then Cauchy-weighted least squares.
    let mut ids = best;
    let mut sigma = 0.0;
    for _ in 0..3 {
        sigma =
            (1.4826 * median(ids.iter().map(|&i| model.residual(i, &x).abs()).collect())).max(1e-4);
        let gate = (3.0 * sigma).clamp(s.threshold_mps, s.max_threshold_mps.max(s.threshold_mps));
        let next: Vec<usize> = usable
            .iter()
            .copied()
            .filter(|&i| model.residual(i, &x).abs() < gate)
            .collect();
        let c = 2.385 * sigma;
        let w: Vec<f64> = next
            .iter()
            .map(|&i| 1.0 / (1.0 + (model.residual(i, &x) / c).powi(2)))
            .collect();
        if next.len() <= u.count() {
            break;
        }
        match model.solve(&next, Some(&w), sigma) {
            Some(refit) => x = refit,
            None => break,
        }
        ids = next;
    }
    // The soft constraint: the static set and its weights found with v_y held at zero, the
    // last fit frees v_y and weighs the constraint in.
    let c = 2.385 * sigma;
    let w: Vec<f64> = ids
        .iter()
        .map(|&i| 1.0 / (1.0 + (model.residual(i, &x) / c).powi(2)))
        .collect();
    let (model, x) = if s.nonholonomic && s.side_slip_mps > 0.0 {
        u.0[1] = true;
        let mut soft = Model::of(d, u);
        soft.slip = Some((1, s.side_slip_mps));
        let x = soft
            .solve(&ids, Some(&w), sigma)
            .ok_or_else(|| CoreError::invalid(&what, "the fit is singular"))?;
        (soft, x)
    } else {
        (model, x)
    };
    let mut is_static = vec![false; d.len()];
    for &i in &ids {
        is_static[i] = true;
    }
    let rms_mps = (ids
        .iter()
        .map(|&i| model.residual(i, &x).powi(2))
        .sum::<f64>()
        / ids.len().max(1) as f64)
        .sqrt();
    let (a, _) = model.design(&ids, Some(&w), sigma);
    let info = a.transpose() * a;
    let cov = info
        .try_inverse()
        .ok_or_else(|| CoreError::invalid(&what, "the fit's information matrix is singular"))?
        * sigma
        * sigma;
    // The covariance of (v_x, v_y, w) from that of the unknowns.
    let planar_slot = [Some(0), Some(1), None, Some(2)];
    let mut slots = Vec::new();
    for (full, on) in u.0.iter().enumerate() {
        if *on {
            slots.push(planar_slot[full]);
        }
    }
    let mut covariance = Matrix3::zeros();
    for (r, sr) in slots.iter().enumerate() {
        for (c, sc) in slots.iter().enumerate() {
            if let (Some(i), Some(j)) = (sr, sc) {
                covariance[(*i, *j)] = cov[(r, c)];
            }
        }
    }
    let (velocity, yaw_rate) = u.motion(&x);
    Ok(EgoVelocity {
        velocity,
        yaw_rate,
        is_static,
        rms_mps,
        sigma_mps: sigma,
        covariance,
    })
}
