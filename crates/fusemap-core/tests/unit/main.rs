//! The unit tests of fusemap_core's modules, one file each, built against the compiled
//! library: `#[cfg(test)]` modules inside the crate would compile the whole crate a second time
//! for `cargo test` (docs/benchmarks.md, issue 35).

mod camera;
mod csv_fields;
mod frame_tree;
mod image;
mod labelled_map;
mod labelled_map_materials;
mod labelled_map_points;
mod labelled_map_radar_returns;
mod labelled_map_scattering;
mod least_squares;
mod point_cloud;
mod pose;
mod radar;
mod radar_arrays;
mod registry;
mod regular_file;
mod seconds;
mod trajectory;
mod visibility;
