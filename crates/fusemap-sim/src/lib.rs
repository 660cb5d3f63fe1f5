//! fusemap-sim: physically based scene and sensor simulators that write datasets in the real
//! file formats of the sensors, with ground truth, so every plug-in can be tested against truth
//! and the same loaders read simulated and real recordings.

pub mod bvh;
pub mod camera;
pub mod dataset;
pub mod error;
pub mod geometry;
pub mod labels;
pub mod lidar;
pub mod materials;
pub mod multispectral;
pub mod noise;
pub mod radar;
pub mod radar_material;
pub mod retroreflector;
pub mod scene;
pub mod spectra;
pub mod workbench;

pub use dataset::{Summary, simulate, verify_checksums};
pub use error::{Result, SimError};
pub use scene::Scene;
