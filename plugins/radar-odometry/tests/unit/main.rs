//! The unit tests of fusemap_radar_odometry's modules, one file each, built against the compiled
//! library: `#[cfg(test)]` modules inside the crate would compile the whole crate a second time
//! for `cargo test` (docs/benchmarks.md, issue 35).

mod anderson;
mod dbscan;
mod divergence;
mod ego_velocity;
mod frames;
mod frames_csv;
mod gicp;
mod icp;
mod icp3d;
mod icp3d_prior;
mod landmark_match;
mod landmarks;
mod ndt;
mod nearest_memory;
mod odometry;
mod platform;
mod sliding_window;
mod trajectory_error;
mod twist;
mod umeyama;
