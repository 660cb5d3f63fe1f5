//! The unit tests of fusemap_radar_lidar's modules, one file each, built against the compiled
//! library: `#[cfg(test)]` modules inside the crate would compile the whole crate a second time
//! for `cargo test` (docs/benchmarks.md, issue 35).

mod affine;
mod association;
mod board_extrinsic;
mod cholesky;
mod evaluation;
mod fitted_transform;
mod lidar_reflectors;
mod p_choice;
mod plane_projection;
mod procrustes;
mod radar_peaks;
mod range_azimuth;
mod tps;
mod tps_basis;
mod weighted_fit;
