//! The plug-in roles: one trait per job, taking and returning core types only.
//!
//! A plug-in never touches files; the pipeline runner and the CLI do. Each role has a marker type
//! implementing [`Role`] so the [`crate::Registry`] can build plug-ins of that role by name.

use crate::camera::CameraModel;
use crate::image::{Image, SpectralImage};
use crate::radar::{RadarScan, SarCapture};
use crate::{CoreError, PointCloud, Pose, Result, Trajectory};
use nalgebra::Point3;
use num_complex::Complex32;

/// A regular grid of voxel centres `origin + (i, j, k) * voxel`, in the aperture's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VoxelGrid {
    pub origin: Point3<f64>,
    /// Edge length, metres.
    pub voxel: f64,
    /// Voxels along x, y, z.
    pub dims: [usize; 3],
}

impl VoxelGrid {
    /// Number of voxels (`None` on overflow).
    pub fn voxel_count(&self) -> Option<usize> {
        self.dims.iter().try_fold(1usize, |a, &b| a.checked_mul(b))
    }

    /// The grid's voxel count, once every index of `voxels` is checked to lie inside it.
    pub fn check_voxels(&self, voxels: &[usize]) -> Result<usize> {
        let count = self
            .voxel_count()
            .ok_or_else(|| CoreError::invalid("voxel grid", "its voxel count overflows"))?;
        match voxels.iter().find(|&&i| i >= count) {
            Some(i) => Err(CoreError::invalid(
                "voxel list",
                format!("voxel {i} lies outside the {:?} grid", self.dims),
            )),
            None => Ok(count),
        }
    }

    /// Centre of voxel `(i, j, k)`.
    pub fn centre(&self, i: usize, j: usize, k: usize) -> Point3<f64> {
        self.origin + nalgebra::Vector3::new(i as f64, j as f64, k as f64) * self.voxel
    }

    /// Centre of the voxel at `index` in [`RadarVolume`]'s order (x fastest, then y, then z).
    pub fn centre_at(&self, index: usize) -> Point3<f64> {
        let [nx, ny, _] = self.dims;
        self.centre(index % nx, (index / nx) % ny, index / (nx * ny))
    }
}

/// A complex reflectivity image on a voxel grid, x fastest then y then z.
#[derive(Debug, Clone, PartialEq)]
pub struct RadarVolume {
    pub grid: VoxelGrid,
    data: Vec<Complex32>,
}

impl RadarVolume {
    /// A volume whose data length must equal the grid's voxel count.
    pub fn new(grid: VoxelGrid, data: Vec<Complex32>) -> Result<Self> {
        let n = grid
            .voxel_count()
            .ok_or_else(|| CoreError::invalid("radar volume", "grid overflows"))?;
        if data.len() != n {
            return Err(CoreError::length("radar volume", data.len(), n));
        }
        Ok(RadarVolume { grid, data })
    }

    /// A volume that is zero but at `voxels`, which take `values` in turn.
    pub fn sparse(
        grid: VoxelGrid,
        voxels: &[usize],
        values: impl IntoIterator<Item = Complex32>,
    ) -> Result<Self> {
        let mut data = vec![Complex32::new(0.0, 0.0); grid.check_voxels(voxels)?];
        for (&i, v) in voxels.iter().zip(values) {
            data[i] = v;
        }
        Ok(RadarVolume { grid, data })
    }

    /// The voxel values.
    pub fn data(&self) -> &[Complex32] {
        &self.data
    }

    /// Voxel magnitudes `|v|`.
    pub fn magnitudes(&self) -> Vec<f32> {
        self.data.iter().map(|v| v.norm()).collect()
    }
}

/// Per-pixel material labels and confidences of a classified image.
#[derive(Debug, Clone, PartialEq)]
pub struct MaterialImage {
    pub width: usize,
    pub height: usize,
    /// Material ids (0 = unknown), row-major.
    pub labels: Vec<u16>,
    /// Confidence of each label in `[0, 1]`.
    pub confidence: Vec<f32>,
}

/// The result of LiDAR-camera registration.
#[derive(Debug, Clone, PartialEq)]
pub struct Registration {
    /// `T_camera_lidar`.
    pub t_camera_lidar: Pose,
    /// Root-mean-square reprojection error of the features used, pixels.
    pub rms_px: f64,
    /// Number of correspondences or features that supported the result.
    pub support: usize,
}

/// A fitted map from one sensor's coordinates to another's (rigid, similarity, affine, TPS...).
pub trait SpatialMapping: Send + Sync {
    /// Maps a point.
    fn apply(&self, p: &Point3<f64>) -> Point3<f64>;
    /// A short name of the model, e.g. `similarity`.
    fn kind(&self) -> &str;
}

/// Forms a complex radar image on `grid` (radar frame at the first scan position) from a raw
/// capture recorded over an aperture.
pub trait RadarImager: Send + Sync {
    fn image(&self, capture: &SarCapture, grid: &VoxelGrid) -> Result<RadarVolume>;

    /// The image at the listed voxels of `grid` only (indices in [`RadarVolume`]'s order, x
    /// fastest), zero at every other voxel: a map needs its radar image only near its
    /// surfaces. The default images the whole grid and clears the rest; an imager that forms
    /// each voxel on its own (back projection) computes only the listed ones.
    fn image_voxels(
        &self,
        capture: &SarCapture,
        grid: &VoxelGrid,
        voxels: &[usize],
    ) -> Result<RadarVolume> {
        grid.check_voxels(voxels)?;
        let full = self.image(capture, grid)?;
        RadarVolume::sparse(*grid, voxels, voxels.iter().map(|&i| full.data[i]))
    }
}

/// Labels each pixel of a reflectance cube with a material.
pub trait MaterialClassifier: Send + Sync {
    fn classify(&self, image: &SpectralImage) -> Result<MaterialImage>;
}

/// Estimates `T_camera_lidar` from a LiDAR cloud and a camera image.
pub trait LidarCameraRegistration: Send + Sync {
    fn register(
        &self,
        cloud: &PointCloud,
        image: &Image,
        camera: &CameraModel,
        initial: &Pose,
    ) -> Result<Registration>;
}

/// Fits a mapping between corresponding points of two sensors.
pub trait ExtrinsicCalibrator: Send + Sync {
    fn fit(&self, from: &[Point3<f64>], to: &[Point3<f64>]) -> Result<Box<dyn SpatialMapping>>;
}

/// Estimates the radar's motion scan by scan.
pub trait Odometry: Send {
    /// Takes the next scan; returns the new pose `T_odom_radar` once one is known.
    fn push(&mut self, scan: &RadarScan) -> Result<Option<Pose>>;
    /// Every pose estimated so far.
    fn trajectory(&self) -> &Trajectory;
}

/// A plug-in role: its name in configs and error messages, and the trait object it builds.
pub trait Role: 'static {
    /// e.g. `radar.imager`.
    const NAME: &'static str;
    type Plugin: ?Sized + 'static;
}

macro_rules! roles {
    ($($marker:ident => $name:literal, $tr:ident;)*) => {$(
        #[doc = concat!("Marker of the `", $name, "` role ([`", stringify!($tr), "`]).")]
        pub struct $marker;
        impl Role for $marker {
            const NAME: &'static str = $name;
            type Plugin = dyn $tr;
        }
    )*};
}

roles! {
    RadarImagerRole => "radar.imager", RadarImager;
    MaterialClassifierRole => "multispectral.classifier", MaterialClassifier;
    LidarCameraRole => "lidar_camera.registration", LidarCameraRegistration;
    ExtrinsicCalibratorRole => "radar_lidar.calibrator", ExtrinsicCalibrator;
    OdometryRole => "radar.odometry", Odometry;
}
