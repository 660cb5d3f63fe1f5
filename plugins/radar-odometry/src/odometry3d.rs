//! The SE(3) mode of the radar odometry, for a radar that does not stay level (a handheld
//! rig, a drone, a robot on ramps): the ego-velocity has three components (no planar
//! constraint), landmarks are clustered in 3-D, and each frame's motion is a full rigid
//! transform. Methods: `landmark-icp` (landmarks and matches as in the planar mode, then 3-D
//! point-to-point ICP of the matched landmarks' points weighed against the Doppler prior,
//! [`crate::icp3d_prior`]), `icp` (plain scan-to-scan 3-D ICP of all points from no motion,
//! [`crate::icp3d`]) and `doppler` (dead reckoning). The prior is the two frames' mean Doppler
//! velocity times the time step, turned by the last frame's rotation rate.

use crate::ego_velocity::EgoSettings;
use crate::frames::Frame;
use crate::icp3d::{Icp3dSettings, icp_3d};
use crate::icp3d_prior::{Prior3, icp_3d_with_prior};
use crate::landmarks::Landmark;
use crate::odometry::{
    FrameReport, Method, OdometrySettings, doppler_twist, frame_landmarks, kept, matched_points,
    static_frames, step_seconds,
};
use fusemap_core::{CoreError, Pose, Result, Trajectory};
use nalgebra::{Point3, Translation3, UnitQuaternion, Vector3};

/// Runs the SE(3) odometry over `frames` (at least two, in time order).
pub(crate) fn odometry_3d(
    frames: &[Frame],
    s: &OdometrySettings,
) -> Result<(Trajectory, Vec<FrameReport>)> {
    if matches!(
        s.method,
        Method::DopplerIcp | Method::Ndt | Method::DopplerWindow
    ) {
        return Err(CoreError::invalid(
            "odometry",
            format!(
                "{:?} is planar only: the SE(3) mode runs landmark-icp, icp or doppler",
                s.method
            ),
        ));
    }
    let ego = EgoSettings {
        planar: false,
        ..s.ego
    };
    let (mut reports, clouds) = static_frames(frames, s, &ego);
    let marks: Vec<Vec<Landmark<3>>> = frame_landmarks(&clouds, s, &mut reports)?;
    let positions: Vec<Vec<Point3<f64>>> = clouds
        .iter()
        .map(|c| c.iter().map(|d| d.position).collect())
        .collect();
    let mut trajectory = Trajectory::new();
    let mut pose = Pose::identity();
    trajectory.push(frames[0].stamp_ns, pose)?;
    let (mut last_v, mut turn_rate) = (Vector3::zeros(), Vector3::zeros());
    for k in 1..frames.len() {
        let dt = step_seconds(frames, k)?;
        let (v, _) = doppler_twist(&reports, k, &mut last_v);
        let prior = Pose::from_parts(
            Translation3::from(v * dt),
            UnitQuaternion::from_scaled_axis(turn_rate * dt),
        );
        let step = match s.method {
            Method::Icp => {
                let settings = Icp3dSettings {
                    max_correspondence_m: s.icp.max_pair_m,
                    min_pairs: s.icp.min_pairs,
                    ..Icp3dSettings::default()
                };
                let step = icp_3d(
                    &positions[k],
                    &positions[k - 1],
                    Pose::identity(),
                    &settings,
                )
                .map(|r| r.pose);
                kept(step, Pose::identity(), &mut reports[k])
            }
            Method::LandmarkIcp => {
                let carry = |key: &[f64; 3]| (prior * Point3::from(*key)).coords.into();
                let guess = Prior3 {
                    pose: prior,
                    sigma: s.prior_sigma_3d,
                };
                let step = matched_points(&marks, &positions, k, carry, s, &mut reports[k])
                    .and_then(|(source, target)| {
                        icp_3d_with_prior(&source, &target, guess, &s.icp)
                    });
                let t = kept(step, prior, &mut reports[k]);
                turn_rate = t.rotation.scaled_axis() / dt;
                t
            }
            _ => prior,
        };
        pose *= step;
        trajectory.push(frames[k].stamp_ns, pose)?;
    }
    Ok((trajectory, reports))
}
