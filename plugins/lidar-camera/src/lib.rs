//! fusemap's LiDAR-camera registration (seed 002 section 5.1): camera intrinsics from views of
//! a chessboard's corners ([`intrinsics`], Zhang's method); a first extrinsic from
//! LiDAR-pixel pairs by the normalised direct linear transform with RQ decomposition
//! ([`dlt`]; with the camera's distortion removed and checked against its focal length as the
//! edge refinement's start, [`dlt_start`]), or by PnP when the intrinsics are known, inside RANSAC ([`pnp`]), and the
//! per-point reprojection report of the paper's Tables 1-2 ([`report`]); the refinement on
//! edges after Yuan et al. 2021: planes in voxels ([`voxel_planes`]), their intersections as
//! LiDAR edges ([`lidar_edges`]), a spinning LiDAR's silhouettes from range jumps along and
//! between its laser rings ([`depth_edges`]), sub-pixel Canny edges with their directions in
//! kiddo trees ([`image_edges`]), the coarse search and point-to-line fit ([`edge_refine`])
//! and the fit's standard deviations and unfixed axes ([`refine_quality`]); and LiDAR points
//! coloured from the RGB image ([`colourise`]).

pub mod chessboard;
pub mod colourise;
pub mod depth_edges;
pub mod dlt;
pub mod dlt_start;
pub mod edge_distance_maps;
pub mod edge_refine;
pub mod image_edges;
pub mod intrinsics;
pub mod least_squares;
pub mod lidar_edges;
pub mod pnp;
pub mod refine_quality;
pub mod report;
pub mod voxel_planes;

use nalgebra::{Point2, Point3};

/// One LiDAR point (LiDAR frame, metres) and the pixel it appears at.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pair {
    pub point: Point3<f64>,
    pub pixel: Point2<f64>,
}
