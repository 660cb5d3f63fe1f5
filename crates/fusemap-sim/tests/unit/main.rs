//! The unit tests of fusemap_sim's modules, one file each, built against the compiled
//! library: `#[cfg(test)]` modules inside the crate would compile the whole crate a second time
//! for `cargo test` (docs/benchmarks.md, issue 35).

mod bvh;
mod camera;
mod dataset;
mod geometry;
mod labels;
mod lidar;
mod multispectral;
mod radar_detections;
mod radar_material;
mod radar_sar;
mod radar_scatterers;
mod radar_signal;
mod retroreflector;
mod scene;
mod spectra;
mod spectrum;
mod workbench;
