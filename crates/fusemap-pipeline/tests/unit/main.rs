//! The unit tests of fusemap_pipeline's modules, one file each, built against the compiled
//! library: `#[cfg(test)]` modules inside the crate would compile the whole crate a second time
//! for `cargo test` (docs/benchmarks.md, issue 35).

mod assembly_material_areas;
mod assembly_material_interior;
mod assembly_neighbours;
mod assembly_normals;
mod assembly_outlier_filter;
mod assembly_planar_mesh;
mod assembly_plane_segments;
mod assembly_station_registration;
mod assembly_voxel_filter;
mod classify_job;
mod demo;
mod eval_job;
mod kitti_import;
mod odometry_input;
mod radar_folders;
mod radar_job;
mod radar_map_job;
mod room_job_config;
mod room_job_curve_library;
mod room_job_curve_shape;
mod room_job_radar_layer;
mod room_job_scattering;
mod room_job_stations;
mod room_job_top_view;
mod room_job_truth_check;
mod sample_room;
mod staging;
mod staging_carry;
mod staging_manifest;
