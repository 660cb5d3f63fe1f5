//! The unit tests of fusemap_lidar_camera's modules, one file each, built against the compiled
//! library: `#[cfg(test)]` modules inside the crate would compile the whole crate a second time
//! for `cargo test` (docs/benchmarks.md, issue 35).

mod chessboard;
mod depth_edges;
mod dlt;
mod edge_distance_maps;
mod edge_refine;
mod image_edges;
mod intrinsics;
mod lidar_edges;
mod pnp;
mod refine_quality;
mod report;
mod voxel_planes;
