//! Planar radar odometry over a sequence of frames. For each frame after the first the motion
//! from the previous frame is found one of five ways:
//! - `landmark-icp` (seed 003): the frame's static points are clustered into landmarks with
//!   descriptors ([`crate::landmarks`]), matched to the previous frame's by the descriptors
//!   and the Doppler prior ([`crate::landmark_match`]), and point-to-point ICP of the
//!   matched landmarks' points, the prior weighed in, gives the motion;
//! - `doppler-icp`: the Doppler ego-velocities of both frames (averaged, times the time
//!   step) and the last turn rate give a prior, and point-to-line ICP of this frame's static
//!   points onto a local map (the static points of the last `map_frames` frames, placed by
//!   their poses) refines it, the prior weighed in: along a corridor the walls fix the
//!   sideways motion and the heading, the Doppler the motion along it;
//! - `icp`: ICP of all points onto the previous frame's, from the last step's motion (the
//!   baseline of plain scan-to-scan ICP);
//! - `ndt`: the normal-distributions transform of all points onto a local map of the last
//!   `map_frames` frames' points, placed by their poses (scan to map, as NDT odometry is run:
//!   a single sparse radar scan fills too few cells);
//! - `doppler`: the Doppler prior alone (dead reckoning; it turns with the Doppler yaw rate
//!   where the radars' lever arms make it observable);
//! - `doppler-window`: the Doppler ego-motion fused with scan-to-map matching onto a local
//!   map of keyframes in a sliding-window least squares ([`crate::sliding_window`]).
//!
//! The motions are chained into the trajectory of the radar in the first frame's coordinates.
//! A frame whose ego-velocity fails or jumps beyond a plausible acceleration, or whose ICP
//! fails, keeps the prior and is reported as skipped, with the reason.
//!
//! The prior over a step is the SE(2) exponential of the two frames' mean Doppler velocity
//! and yaw rate ([`crate::twist::se2_exp`]); without a Doppler yaw rate (one radar at the
//! origin) the last step's turn rate stands in. Detections of a platform scan's earlier
//! radars are moved to the scan's time by its ego-motion ([`crate::platform::compensate`]);
//! the `icp` and `ndt` baselines, which do not use the Doppler, move them by the last step's
//! motion (a constant-velocity model) and start each registration from it.

use crate::ego_velocity::{EgoSettings, EgoVelocity, ego_velocity};
use crate::frames::{Detection, Frame};
use crate::icp::{IcpSettings, PairMetric, Prior, icp, icp_with_prior};
use crate::landmark_match::{MatchSettings, match_landmarks};
use crate::landmarks::{Landmark, LandmarkSettings, landmarks};
use crate::ndt::{NdtSettings, ndt};
use crate::platform::compensate;
use crate::sliding_window::{WindowSettings, sliding_window};
use crate::twist::se2_exp;
use fusemap_core::{CoreError, Pose, Result, Trajectory};
use nalgebra::{Isometry2, Matrix3, Point2, Point3, Translation3, UnitQuaternion, Vector3};

/// Planar (SE(2), a ground robot: x, y, heading) or 3-D (SE(3)) motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    Planar,
    Spatial,
}

/// How each frame's motion is found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    LandmarkIcp,
    DopplerIcp,
    Icp,
    Ndt,
    Doppler,
    DopplerWindow,
}

/// Odometry settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OdometrySettings {
    pub method: Method,
    pub mode: Mode,
    pub ego: EgoSettings,
    pub icp: IcpSettings,
    pub ndt: NdtSettings,
    /// Frames in the local map `doppler-icp` and `ndt` register onto.
    pub map_frames: usize,
    /// How far the Doppler prior is trusted per frame: along x, along y (metres), heading
    /// (radians).
    pub prior_sigma: [f64; 3],
    /// The same in the SE(3) mode: along x, y, z (metres), about x, y, z (radians).
    pub prior_sigma_3d: [f64; 6],
    pub landmarks: LandmarkSettings,
    pub matching: MatchSettings,
    /// Fewest landmark matches `landmark-icp` registers on; with fewer the frame keeps the
    /// Doppler prior.
    pub min_matches: usize,
    /// The pair distance of `landmark-icp`'s ICP of matched landmarks' points (the other
    /// methods take `icp.max_pair_m`).
    pub landmark_pair_m: f64,
    /// A frame's ego-velocity that differs from the last one by more than this times the
    /// time between them (plus 0.2 m/s for their noise) is refused: the detections of such
    /// a frame are consistent but move (a passing vehicle filling the view).
    pub max_acceleration_mps2: f64,
    /// The `doppler-window` method's settings.
    pub window: WindowSettings,
}

impl Default for OdometrySettings {
    fn default() -> Self {
        OdometrySettings {
            method: Method::LandmarkIcp,
            mode: Mode::Planar,
            ego: EgoSettings::default(),
            icp: IcpSettings {
                max_pair_m: 0.4,
                ..IcpSettings::default()
            },
            ndt: NdtSettings::default(),
            map_frames: 10,
            prior_sigma: [0.01, 0.05, 0.002],
            prior_sigma_3d: [0.01, 0.05, 0.05, 0.002, 0.002, 0.002],
            landmarks: LandmarkSettings::default(),
            matching: MatchSettings::default(),
            min_matches: 2,
            landmark_pair_m: 0.4,
            max_acceleration_mps2: 5.0,
            window: WindowSettings::default(),
        }
    }
}

impl OdometrySettings {
    /// The settings for a recording that sees `scale` times farther than the indoor radar the
    /// defaults were set for (5 m median range). A detection's cross-range error grows with
    /// its range (a fixed angular error), so the landmarks' DBSCAN radius, the matching gate,
    /// landmark ICP's pair distance and the prior's position tolerances grow by `scale`. The
    /// NDT cell grows by `sqrt(scale)` only: a cell must resolve the structures it models,
    /// and the local map it cuts holds ten scans, dense enough for smaller cells (on the
    /// development drive: 2.1 m cells 19-22 m ATE, 3 m 14-34 m, the linear 4.5 m 86 m). The
    /// prior's heading tolerance grows by `scale^2`: the Doppler yaw rate it
    /// comes from carries the mounts' yaw errors, which grow with the speed, itself larger
    /// where the radar sees farther (a car against a walking robot). The scan-to-scan and
    /// scan-to-map ICPs keep their pair distance: on the development drive a wider one made
    /// both worse (icp 21.4 -> 49.6 m, doppler-icp 10.1 -> 16.8 m ATE).
    pub fn scale_to_range(&mut self, scale: f64) {
        let s = scale.max(1.0);
        self.landmarks.dbscan.eps *= s;
        self.matching.gate_m *= s;
        self.ndt.cell_m *= s.sqrt();
        self.landmark_pair_m *= s;
        self.prior_sigma = [
            self.prior_sigma[0] * s,
            self.prior_sigma[1] * s,
            self.prior_sigma[2] * s * s,
        ];
        self.window.unobserved_turn_rad *= s * s;
    }
}

/// What happened at one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameReport {
    pub stamp_ns: u64,
    /// The Doppler ego-velocity, radar (platform) frame (none when it failed; `icp` and
    /// `ndt` record it without using it).
    pub velocity: Option<Vector3<f64>>,
    /// The Doppler yaw rate, rad/s, where the lever arms make it observable.
    pub yaw_rate: Option<f64>,
    /// The covariance of the Doppler `(v_x, v_y, w)` (zero rows for what was not estimated).
    pub covariance: Option<Matrix3<f64>>,
    /// The range-rate noise scale of its static points (1.4826 MAD), m/s.
    pub doppler_sigma_mps: Option<f64>,
    /// Which of the frame's detections the ego-velocity found static (none when it failed
    /// or was refused).
    pub is_static: Option<Vec<bool>>,
    pub static_points: usize,
    /// The key points of the frame's landmarks, radar frame (`landmark-icp`; z 0 in the
    /// planar mode), and how many matched the previous frame's.
    pub landmarks: Vec<Point3<f64>>,
    pub matches: usize,
    /// Why the frame kept its prior, if it did.
    pub skipped: Option<String>,
}

/// Runs the odometry over `frames` (at least two, in time order).
pub fn odometry(frames: &[Frame], s: &OdometrySettings) -> Result<(Trajectory, Vec<FrameReport>)> {
    if frames.len() < 2 {
        return Err(CoreError::invalid(
            "odometry",
            "at least two frames are needed",
        ));
    }
    if s.mode == Mode::Spatial {
        return crate::odometry3d::odometry_3d(frames, s);
    }
    let (mut reports, detections) = static_frames(frames, s, &s.ego);
    let clouds: Vec<Vec<Point2<f64>>> = detections
        .iter()
        .map(|c| c.iter().map(|d| d.position.xy()).collect())
        .collect();
    if s.method == Method::DopplerWindow {
        let poses = sliding_window(frames, &detections, &mut reports, &s.window)?;
        let mut trajectory = Trajectory::new();
        for (f, p) in frames.iter().zip(&poses) {
            trajectory.push(f.stamp_ns, lift(p))?;
        }
        return Ok((trajectory, reports));
    }
    let marks: Vec<Vec<Landmark<2>>> = frame_landmarks(&detections, s, &mut reports)?;
    let mut trajectory = Trajectory::new();
    let mut pose = Isometry2::identity();
    let mut placed = vec![pose];
    trajectory.push(frames[0].stamp_ns, lift(&pose))?;
    let (mut last_v, mut turn_rate) = (Vector3::zeros(), 0.0);
    // The baselines' constant-velocity model: the last step's motion per second.
    let mut last_step = (Vector3::zeros(), 0.0);
    // The baselines' clouds: every detection, deskewed by the constant-velocity model.
    let mut raw: Vec<Vec<Point2<f64>>> = vec![clouds[0].clone()];
    for k in 1..frames.len() {
        let dt = step_seconds(frames, k)?;
        let (v, w) = doppler_twist(&reports, k, &mut last_v);
        let prior = se2_exp(v.xy(), w.unwrap_or(turn_rate), dt);
        let next = match s.method {
            Method::Doppler | Method::DopplerWindow => pose * prior,
            Method::Icp | Method::Ndt => {
                let mut moved = frames[k].detections.clone();
                compensate(&mut moved, last_step.0, last_step.1);
                let a: Vec<Point2<f64>> = moved.iter().map(|d| d.position.xy()).collect();
                let guess = se2_exp(last_step.0.xy(), last_step.1, dt);
                let next = match s.method {
                    Method::Ndt => {
                        let map = local_map(&raw, &placed, k, s.map_frames);
                        let g = pose * guess;
                        kept(ndt(&a, &map, g, &s.ndt), g, &mut reports[k])
                    }
                    _ => pose * kept(icp(&a, &raw[k - 1], guess, &s.icp), guess, &mut reports[k]),
                };
                // `next` itself becomes the pose: `pose * (pose^-1 * next)` would multiply
                // the rotation's unit complex number by its squared modulus, doubling its
                // rounding error every scan until it overflows.
                let t = pose.inverse() * next;
                last_step = (
                    Vector3::new(t.translation.x, t.translation.y, 0.0) / dt,
                    t.rotation.angle() / dt,
                );
                raw.push(a);
                next
            }
            Method::LandmarkIcp => {
                let carry = |key: &[f64; 2]| {
                    let p = prior * Point2::new(key[0], key[1]);
                    [p.x, p.y]
                };
                let guess = Prior {
                    pose: prior,
                    sigma: s.prior_sigma,
                };
                let pairing = IcpSettings {
                    max_pair_m: s.landmark_pair_m,
                    ..s.icp
                };
                let step = matched_points(&marks, &clouds, k, carry, s, &mut reports[k]).and_then(
                    |(source, target)| {
                        icp_with_prior(&source, &target, guess, PairMetric::PointToPoint, &pairing)
                    },
                );
                let t = kept(step, prior, &mut reports[k]);
                turn_rate = t.rotation.angle() / dt;
                pose * t
            }
            Method::DopplerIcp => {
                let map = local_map(&clouds, &placed, k, s.map_frames);
                let guess = Prior {
                    pose: pose * prior,
                    sigma: s.prior_sigma,
                };
                let step = icp_with_prior(&clouds[k], &map, guess, PairMetric::PointToLine, &s.icp);
                let t = kept(step, guess.pose, &mut reports[k]);
                turn_rate = (pose.inverse() * t).rotation.angle() / dt;
                t
            }
        };
        pose = next;
        placed.push(pose);
        trajectory.push(frames[k].stamp_ns, lift(&pose))?;
    }
    Ok((trajectory, reports))
}

/// The local map before frame `k`: the clouds of the last `frames` frames (at least one),
/// each placed by its pose.
fn local_map(
    clouds: &[Vec<Point2<f64>>],
    placed: &[Isometry2<f64>],
    k: usize,
    frames: usize,
) -> Vec<Point2<f64>> {
    let from = k.saturating_sub(frames.max(1));
    (from..k)
        .flat_map(|j| clouds[j].iter().map(move |p| placed[j] * p))
        .collect()
}

/// Each frame's report and the detections it registers with: the static ones (by the
/// Doppler ego-velocity, `ego`, refused when it jumps), all of them for `icp` and `ndt`, none
/// when the ego-velocity failed.
pub(crate) fn static_frames(
    frames: &[Frame],
    s: &OdometrySettings,
    ego: &EgoSettings,
) -> (Vec<FrameReport>, Vec<Vec<Detection>>) {
    let mut accepted: Option<(u64, Vector3<f64>)> = None;
    frames
        .iter()
        .map(|f| {
            let e = ego_velocity(&f.detections, ego, f.stamp_ns)
                .and_then(|e| plausible(e, accepted, f.stamp_ns, s.max_acceleration_mps2));
            let is_static = e.as_ref().ok().map(|e| e.is_static.clone());
            let baseline = matches!(s.method, Method::Icp | Method::Ndt);
            let (mut report, cloud) = match e {
                Ok(e) => {
                    accepted = Some((f.stamp_ns, e.velocity));
                    // The baselines register every detection as measured; the Doppler is
                    // recorded for the divergence check alone.
                    let cloud = if baseline {
                        f.detections.clone()
                    } else {
                        let mut pts: Vec<Detection> = f
                            .detections
                            .iter()
                            .zip(&e.is_static)
                            .filter(|(_, st)| **st)
                            .map(|(d, _)| *d)
                            .collect();
                        compensate(&mut pts, e.velocity, e.yaw_rate.unwrap_or(0.0));
                        pts
                    };
                    let mut r = report(f.stamp_ns, Some(e.velocity), cloud.len(), None);
                    r.yaw_rate = e.yaw_rate;
                    r.covariance = Some(e.covariance);
                    r.doppler_sigma_mps = Some(e.sigma_mps);
                    (r, cloud)
                }
                Err(_) if baseline => (
                    report(f.stamp_ns, None, f.detections.len(), None),
                    f.detections.clone(),
                ),
                Err(err) => {
                    tracing::debug!("{err}");
                    (
                        report(f.stamp_ns, None, 0, Some(err.to_string())),
                        Vec::new(),
                    )
                }
            };
            report.is_static = is_static;
            (report, cloud)
        })
        .unzip()
}

/// Each frame's landmarks in `D` dimensions (`landmark-icp`; none for the other methods),
/// their key points noted in the frames' reports.
pub(crate) fn frame_landmarks<const D: usize>(
    clouds: &[Vec<Detection>],
    s: &OdometrySettings,
    reports: &mut [FrameReport],
) -> Result<Vec<Vec<Landmark<D>>>> {
    if s.method != Method::LandmarkIcp {
        return Ok(vec![Vec::new(); clouds.len()]);
    }
    clouds
        .iter()
        .zip(reports)
        .map(|(cloud, report)| {
            let at: Vec<[f64; D]> = cloud
                .iter()
                .map(|d| std::array::from_fn(|i| d.position[i]))
                .collect();
            let level: Vec<f64> = cloud.iter().map(|d| d.intensity).collect();
            let marks = landmarks(&at, &level, &s.landmarks)?;
            report.landmarks = marks
                .iter()
                .map(|l| Point3::new(l.key[0], l.key[1], l.key.get(2).copied().unwrap_or(0.0)))
                .collect();
            Ok(marks)
        })
        .collect()
}

/// The points of frame `k`'s landmarks matched to frame `k - 1`'s (`carry` takes a key of
/// frame `k` by the prior into frame `k - 1`), and of their matches, for ICP; the number of
/// matches goes into `report`. Fails with fewer than `min_matches` matches.
pub(crate) fn matched_points<const D: usize, T: Copy>(
    marks: &[Vec<Landmark<D>>],
    clouds: &[Vec<T>],
    k: usize,
    carry: impl Fn(&[f64; D]) -> [f64; D],
    s: &OdometrySettings,
    report: &mut FrameReport,
) -> Result<(Vec<T>, Vec<T>)> {
    let matches = match_landmarks(&marks[k], &marks[k - 1], carry, &s.matching);
    report.matches = matches.len();
    if matches.len() < s.min_matches {
        return Err(CoreError::invalid(
            "landmark ICP",
            format!(
                "{} of {} landmarks matched, at least {} needed",
                matches.len(),
                marks[k].len(),
                s.min_matches
            ),
        ));
    }
    let gather = |frame: usize, pick: fn(&(usize, usize)) -> usize| {
        matches
            .iter()
            .flat_map(|m| marks[frame][pick(m)].members.iter())
            .map(|&i| clouds[frame][i])
            .collect::<Vec<T>>()
    };
    Ok((gather(k, |m| m.0), gather(k - 1, |m| m.1)))
}

/// The seconds from frame `k - 1` to frame `k`; an error when they are not in time order.
pub fn step_seconds(frames: &[Frame], k: usize) -> Result<f64> {
    if frames[k].stamp_ns <= frames[k - 1].stamp_ns {
        return Err(CoreError::invalid(
            format!("frame {}", frames[k].stamp_ns),
            "frames are not in time order",
        ));
    }
    Ok((frames[k].stamp_ns - frames[k - 1].stamp_ns) as f64 * 1e-9)
}

/// The Doppler dead reckoning of `frames` from their reports' ego-motions (what the
/// `doppler` method gives): each step the SE(2) exponential of [`doppler_twist`], no turn
/// where there is no yaw rate.
pub fn dead_reckoning(frames: &[Frame], reports: &[FrameReport]) -> Result<Vec<Pose>> {
    let mut last = Vector3::zeros();
    let mut pose = Isometry2::identity();
    let mut out = vec![lift(&pose)];
    for k in 1..frames.len().min(reports.len()) {
        let dt = step_seconds(frames, k)?;
        let (v, w) = doppler_twist(reports, k, &mut last);
        pose *= se2_exp(v.xy(), w.unwrap_or(0.0), dt);
        out.push(lift(&pose));
    }
    Ok(out)
}

/// The Doppler velocity and yaw rate over the step into frame `k`: the mean of the two
/// frames' (a frame without one takes its neighbour's, both without take `last`, which it
/// updates); the yaw rate only where both frames, or the one that has a velocity, have one.
pub(crate) fn doppler_twist(
    reports: &[FrameReport],
    k: usize,
    last: &mut Vector3<f64>,
) -> (Vector3<f64>, Option<f64>) {
    let (a, b) = (&reports[k], &reports[k - 1]);
    let now = a.velocity.or(b.velocity).unwrap_or(*last);
    let before = b.velocity.unwrap_or(now);
    *last = now;
    let w = match (a.velocity.and(a.yaw_rate), b.velocity.and(b.yaw_rate)) {
        (Some(x), Some(y)) => Some(0.5 * (x + y)),
        (Some(x), None) if b.velocity.is_none() => Some(x),
        (None, Some(y)) if a.velocity.is_none() => Some(y),
        _ => None,
    };
    ((now + before) * 0.5, w)
}

/// `e`, unless its velocity jumps from the last accepted one (at `last`) by more than
/// `max_acceleration` allows.
fn plausible(
    e: EgoVelocity,
    last: Option<(u64, Vector3<f64>)>,
    stamp_ns: u64,
    max_acceleration: f64,
) -> Result<EgoVelocity> {
    let Some((then, v)) = last.filter(|(then, _)| *then < stamp_ns) else {
        return Ok(e);
    };
    let dt = (stamp_ns - then) as f64 * 1e-9;
    let jump = (e.velocity - v).norm();
    if jump > max_acceleration * dt + 0.2 {
        return Err(CoreError::invalid(
            format!("frame {stamp_ns}"),
            format!(
                "the ego-velocity jumps by {jump:.2} m/s in {dt:.3} s: its consistent \
                 detections are taken to be moving, not static"
            ),
        ));
    }
    Ok(e)
}

/// The motion `step` found, or `fallback` with the failure logged and reported.
pub(crate) fn kept<T>(step: Result<T>, fallback: T, report: &mut FrameReport) -> T {
    step.unwrap_or_else(|err| {
        tracing::debug!("frame {}: {err}", report.stamp_ns);
        report.skipped.get_or_insert(err.to_string());
        fallback
    })
}

fn report(
    stamp_ns: u64,
    velocity: Option<Vector3<f64>>,
    n: usize,
    skipped: Option<String>,
) -> FrameReport {
    FrameReport {
        stamp_ns,
        velocity,
        yaw_rate: None,
        covariance: None,
        doppler_sigma_mps: None,
        is_static: None,
        static_points: n,
        landmarks: Vec::new(),
        matches: 0,
        skipped,
    }
}

/// A planar pose as a 3-D one (z up).
fn lift(p: &Isometry2<f64>) -> Pose {
    Pose::from_parts(
        Translation3::new(p.translation.x, p.translation.y, 0.0),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), p.rotation.angle()),
    )
}
