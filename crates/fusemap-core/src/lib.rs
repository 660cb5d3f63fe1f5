//! fusemap-core: the types and traits every fusemap crate and plug-in shares.
//!
//! Units are SI (metres, seconds, radians); frames are right-handed with Z up, x forward and y left
//! (ROS REP 103); timestamps are `u64` nanoseconds. A pose named `T_parent_child` maps coordinates
//! of the child frame into the parent frame. This crate knows no file formats: `fusemap-io` does.

pub mod camera;
pub mod csv_fields;
pub mod error;
pub mod frame_tree;
pub mod image;
pub mod labelled_map;
pub mod least_squares;
pub mod plugin;
pub mod point_cloud;
pub mod pose;
pub mod pose_vector;
pub mod radar;
pub mod radar_arrays;
pub mod registry;
pub mod regular_file;
pub mod seconds;
pub mod trajectory;
pub mod visibility;

pub use error::{CoreError, Result};
pub use frame_tree::{FrameTransform, FrameTree};
pub use labelled_map::{
    LabelledMap, MapPoint, MapPoints, Material, MaterialTable, Mesh, Provenance, RadarReturns,
    ScatteringCurve, Sensor, SensorTable,
};
pub use point_cloud::{AttributeColumn, PointCloud};
pub use pose::{Pose, PoseDef, PoseRecord};
pub use registry::Registry;
pub use trajectory::{Trajectory, TrajectorySample};
