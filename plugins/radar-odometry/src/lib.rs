//! fusemap's radar odometry (seed 003): radar detection frames ([`frames`], from CSV by
//! [`frames_csv`]) and several radars combined on one platform ([`platform`]); the
//! ego-velocity from the Doppler of static points, least squares inside RANSAC
//! ([`ego_velocity`], eq 8); DBSCAN on a grid ([`dbscan`]); landmarks with their descriptors
//! ([`landmarks`], Algorithm 1) and their matching ([`landmark_match`], eqs 6-7); planar ICP
//! with and without a prior ([`icp`]), NDT ([`ndt`]), 3-D ICP ([`icp3d`]: point-to-point,
//! point-to-plane and generalized ICP; with a prior,
//! [`icp3d_prior`]); the landmark-ICP odometry and its baselines, planar and SE(3)
//! ([`odometry`]); and the absolute and relative trajectory errors as evo computes them
//! ([`trajectory_error`], with the [`umeyama`] alignment).

#[doc(hidden)]
pub mod anderson;
pub mod dbscan;
pub mod divergence;
pub mod ego_velocity;
pub mod frames;
pub mod frames_csv;
#[doc(hidden)]
pub mod gicp;
pub mod icp;
pub mod icp3d;
pub mod icp3d_prior;
pub mod landmark_match;
pub mod landmarks;
pub mod ndt;
#[doc(hidden)]
pub mod nearest_memory;
pub mod odometry;
mod odometry3d;
pub mod platform;
pub mod sliding_window;
pub mod trajectory_error;
pub mod twist;
pub mod umeyama;
