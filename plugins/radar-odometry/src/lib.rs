//! fusemap's radar odometry (seed 003), first part: radar detection frames from CSV
//! ([`frames`]) and the ego-velocity from the Doppler of static points, least squares inside
//! RANSAC ([`ego_velocity`], eq 8).

pub mod ego_velocity;
pub mod frames;
