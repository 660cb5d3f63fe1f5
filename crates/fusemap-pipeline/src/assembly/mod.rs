//! Map assembly: the geometric steps that turn registered LiDAR scans into the map's points,
//! normals and mesh, and the fusion of radar scattering onto them. Each step is one file; the
//! room-model job ([`crate::room_job`]) runs them in order.

pub mod material_areas;
pub mod material_interior;
pub mod neighbours;
pub mod normals;
pub mod outlier_filter;
pub mod planar_mesh;
pub mod plane_segments;
pub mod station_registration;
pub mod voxel_filter;
