//! The radar half of the simulator: FMCW MIMO raw data (the dechirped IF signal of every TX-RX
//! pair over the exact bistatic path), SAR scans written as TI DCA1000 captures, and
//! detection-level frames with Doppler for radar odometry.

pub use fusemap_core::radar_arrays as arrays;
pub mod calibration_capture;
pub mod detections;
pub mod sar;
pub mod scatterers;
pub mod signal;
