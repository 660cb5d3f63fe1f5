//! fusemap-io: reading and writing the files fusemap meets.
//!
//! Every reader checks sizes taken from headers against the file length before allocating and
//! reports malformed input as an [`IoError`] naming the file, the byte offset and the problem.
//! Every writer is atomic ([`atomic::write_atomic`]).

pub mod atomic;
pub mod axis_order;
mod bytes_reader;
pub mod camera_yaml;
pub mod cloud_view;
pub mod dca1000;
pub mod error;
pub mod format;
pub mod glb;
pub mod input_file;
pub mod inspect;
pub mod int16_wrap;
pub mod kitti;
pub mod labelme;
pub mod manifest;
pub mod mcap_file;
pub mod npy;
pub mod pcd;
pub mod ply;
pub mod png;
mod pointcloud2;
pub mod points_csv;
pub mod radar_scans;
mod scalar;
pub mod test_map;
pub mod text_lines;
pub mod ti_capture;
pub mod ti_cfg;
pub mod tum;

pub use cloud_view::CloudView;
pub use error::{IoError, Result};
pub use format::{MapFormat, read_cloud, read_map, write_map};
pub use inspect::{Inspection, inspect};
