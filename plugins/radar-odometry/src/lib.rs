//! fusemap's radar odometry (seed 003), first part: radar detection frames from CSV
//! ([`frames`]); the ego-velocity from the Doppler of static points, least squares inside
//! RANSAC ([`ego_velocity`], eq 8); planar ICP, point-to-point and point-to-line with a prior
//! ([`icp`]); the Doppler-ICP odometry and its baselines ([`odometry`]); and the absolute and
//! relative trajectory errors as evo computes them ([`trajectory_error`]).

pub mod dbscan;
pub mod ego_velocity;
pub mod frames;
pub mod frames_csv;
pub mod icp;
pub mod icp3d;
pub mod landmark_match;
pub mod landmarks;
pub mod ndt;
pub mod odometry;
pub mod platform;
pub mod trajectory_error;
pub mod umeyama;
