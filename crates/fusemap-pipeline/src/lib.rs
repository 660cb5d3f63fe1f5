//! fusemap-pipeline: runs fusemap jobs and assembles their results into the labelled map.
//!
//! It holds the room-model job behind `fusemap run` ([`room_job`], with the map-assembly
//! steps of [`assembly`]), the demo job ([`demo`]), the generator of the bundled sample map
//! ([`sample_room`]), the radar imaging, calibration and frame detection jobs ([`radar_job`]), the material
//! classification jobs ([`classify_job`]) and the helpers that write their outputs
//! ([`outputs`]).

pub mod assembly;
pub mod calibrate_job;
pub mod chart;
pub mod classify_job;
pub mod demo;
pub mod error;
pub mod eval_job;
pub mod frame_input;
pub mod kitti_import;
pub mod lidar_camera_job;
pub mod odometry_input;
pub mod odometry_job;
pub mod outputs;
pub mod radar_board_job;
pub mod radar_folders;
pub mod radar_frames_image;
pub mod radar_job;
pub mod radar_lidar_job;
pub mod radar_map_job;
pub mod register_job;
pub mod room_job;
pub mod sample_room;
pub mod staging;
pub mod ti_frames;
pub mod truth;
pub mod truth_csv;

pub use error::{PipelineError, Result};
