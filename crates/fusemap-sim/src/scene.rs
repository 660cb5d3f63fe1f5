//! Scene files: the TOML description of a room, its objects, its materials, the sensor head and
//! where it records. [`Scene::load`] parses and checks it; every error names the file and item.
//!
//! Frames: the map is Z up. A station places the *platform* in the map; the sensor head sits on a
//! turntable that turns about the platform's z axis; each sensor has a mount pose on the head.
//! Sensor mount poses are given in the body convention (x forward, z up); cameras are turned into
//! OpenCV optical frames (z forward, x right, y down) internally and in every written file.

use crate::error::{Result, SimError};
use crate::spectra::SpectralLibrary;
use fusemap_core::Pose;
use nalgebra::{Point3, Rotation3, UnitQuaternion, Vector3};
use serde::Deserialize;
use std::collections::BTreeSet;
use std::path::Path;

pub use fusemap_core::PoseDef;

/// One material of the scene.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MaterialDef {
    /// Label id in the map and the masks (1..); 0 is reserved for unknown.
    pub id: u16,
    pub name: String,
    /// Spectral class: a class of the bundled spectra (`concrete`, `paint`, `wood`, `metal`,
    /// `ceramic_tile`), `glass` (Fresnel, n = 1.52) or `white` (a 99 % diffuse reference).
    pub class: String,
    /// Display colour.
    pub colour: [u8; 3],
    /// Linear RGB albedo for the RGB camera.
    pub albedo: [f64; 3],
    /// ITU-R P.2040 entry for the radar (`concrete`, `glass`, `wood`, `metal`, `plasterboard`,
    /// `marble`); defaults follow the class.
    #[serde(default)]
    pub radar: Option<String>,
    /// RMS surface roughness, mm (used by the radar model).
    #[serde(default)]
    pub roughness_mm: f64,
}

/// A rectangle of another material on a wall.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RegionDef {
    /// `x-` (the wall at x = 0), `x+`, `y-` or `y+`.
    pub wall: String,
    pub material: String,
    /// Along the wall from its corner nearest the origin, metres.
    pub u: [f64; 2],
    /// Height above the floor, metres.
    pub v: [f64; 2],
}

/// The room: an axis-aligned box from the origin to `size`.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RoomDef {
    pub size: [f64; 3],
    pub floor: String,
    pub ceiling: String,
    pub walls: String,
    #[serde(default)]
    pub regions: Vec<RegionDef>,
}

/// An axis-aligned box (furniture).
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BoxDef {
    pub material: String,
    pub min: [f64; 3],
    pub max: [f64; 3],
}

/// An upright cylinder standing on `base`.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CylinderDef {
    pub material: String,
    pub base: [f64; 3],
    pub radius: f64,
    pub height: f64,
}

/// A trihedral corner reflector: three mutually perpendicular triangular plates of edge length
/// `edge` meeting at `apex`, opening towards `facing`.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ReflectorDef {
    pub material: String,
    pub apex: [f64; 3],
    pub edge: f64,
    pub facing: [f64; 3],
}

/// A planar chessboard: `squares` (columns, rows) squares of side `square`, its first corner at
/// `pose`'s origin, lying in the pose's x-y plane.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ChessboardDef {
    pub squares: [u32; 2],
    pub square: f64,
    pub pose: PoseDef,
}

/// A point light with an ambient term (fractions of the full white level).
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LightDef {
    pub position: [f64; 3],
    #[serde(default = "default_ambient")]
    pub ambient: f64,
}

fn default_ambient() -> f64 {
    0.25
}

/// LiDAR settings (Livox Mid-70 class by default).
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LidarDef {
    pub mount: PoseDef,
    #[serde(default = "d_fov")]
    pub fov_deg: f64,
    #[serde(default = "d_rate")]
    pub points_per_second: f64,
    #[serde(default = "d_scan")]
    pub scan_seconds: f64,
    #[serde(default = "d_noise")]
    pub range_noise_m: f64,
    #[serde(default = "d_range")]
    pub max_range_m: f64,
}

fn d_fov() -> f64 {
    70.4
}
fn d_rate() -> f64 {
    100_000.0
}
fn d_scan() -> f64 {
    0.5
}
fn d_noise() -> f64 {
    0.02
}
fn d_range() -> f64 {
    90.0
}

/// A pinhole camera with Brown-Conrady distortion (RGB or multispectral). Defaults: 2048 x
/// 1536 pixels, focal length 0.9 x width (a 58 degree horizontal field of view), principal
/// point at the image centre, no distortion.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CameraDef {
    pub mount: PoseDef,
    #[serde(default = "d_width")]
    pub width: u32,
    #[serde(default = "d_height")]
    pub height: u32,
    #[serde(default)]
    pub fx: Option<f64>,
    #[serde(default)]
    pub fy: Option<f64>,
    #[serde(default)]
    pub cx: Option<f64>,
    #[serde(default)]
    pub cy: Option<f64>,
    #[serde(default)]
    pub distortion: [f64; 5],
    /// Gaussian read noise, digital numbers.
    #[serde(default = "d_cam_noise")]
    pub noise_dn: f64,
}

fn d_cam_noise() -> f64 {
    2.0
}
fn d_width() -> u32 {
    2048
}
fn d_height() -> u32 {
    1536
}

impl CameraDef {
    /// The intrinsics, defaults filled in.
    pub fn model(&self) -> fusemap_core::camera::CameraModel {
        let (w, h) = (f64::from(self.width), f64::from(self.height));
        let f = self.fx.or(self.fy).unwrap_or(0.9 * w);
        fusemap_core::camera::CameraModel {
            width: self.width,
            height: self.height,
            fx: self.fx.unwrap_or(f),
            fy: self.fy.unwrap_or(f),
            cx: self.cx.unwrap_or((w - 1.0) / 2.0),
            cy: self.cy.unwrap_or((h - 1.0) / 2.0),
            distortion: self.distortion,
        }
    }
}

/// The multispectral snapshot camera: a camera plus its filter array settings.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MultispectralDef {
    pub camera: CameraDef,
    /// Full width at half maximum of every band, nm.
    #[serde(default = "d_fwhm")]
    pub fwhm_nm: f64,
    /// Electrons for a 99 % white at normal incidence under the reference exposure.
    #[serde(default = "d_full")]
    pub white_electrons: f64,
    /// Read noise, electrons.
    #[serde(default = "d_read")]
    pub read_noise_e: f64,
    /// Dark level, digital numbers.
    #[serde(default = "d_dark")]
    pub dark_dn: f64,
}

fn d_fwhm() -> f64 {
    15.0
}
fn d_full() -> f64 {
    40_000.0
}
fn d_read() -> f64 {
    6.0
}
fn d_dark() -> f64 {
    1_000.0
}

/// A place the platform stops at, and what is recorded there.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StationDef {
    pub platform: PoseDef,
    #[serde(default)]
    pub turntable_deg: f64,
    #[serde(default)]
    pub lidar: bool,
    #[serde(default)]
    pub camera: bool,
    #[serde(default)]
    pub multispectral: bool,
    /// Colour temperature of the illuminant for multispectral captures, kelvin.
    #[serde(default = "d_illum")]
    pub illuminant_k: f64,
}

fn d_illum() -> f64 {
    3_000.0
}

/// Seed 000's workbench calibration set (see [`crate::workbench`]).
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct WorkbenchDef {
    /// Table size (x, y), metres.
    pub table: [f64; 2],
    /// Grid of target positions (columns, rows); positions beyond `targets` are dropped.
    pub grid: [u32; 2],
    pub targets: u32,
    pub cylinder_radius: f64,
    pub cylinder_height: f64,
    pub marker_noise_m: f64,
    pub radar_noise_m: f64,
    /// The radar at table level, looking across the table: `T_table_radar`.
    pub radar: PoseDef,
    /// The overhead camera: `T_table_camera` (body convention, looking down = pitch 90).
    pub camera: PoseDef,
}

/// The radar and its signal settings.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RadarDef {
    /// `iwr6843isk`, `iwr6843isk-azimuth` (TX1 and TX3, seed 001), `iwr6843isk-vertical` (the same, rolled 90 degrees), `mmwcas`, or `custom` with
    /// `tx` and `rx` positions (metres, radar frame).
    pub array: String,
    #[serde(default)]
    pub tx: Vec<[f64; 3]>,
    #[serde(default)]
    pub rx: Vec<[f64; 3]>,
    /// `T_head_radar`: boresight along the radar's x axis, antennas in its y-z plane.
    pub mount: PoseDef,
    pub chirp: fusemap_core::radar::ChirpConfig,
    /// Per-sample SNR of a 1 m^2 target at 1 m, dB.
    #[serde(default = "d_snr")]
    pub snr_db: f64,
    /// Amplitude of the TX-RX leakage tone (0: none), ADC units.
    #[serde(default)]
    pub leakage: f64,
    /// Full cone angle of the antenna beam, degrees; nothing outside it returns.
    #[serde(default = "d_radar_fov")]
    pub fov_deg: f64,
    /// Spacing of surface scatterers, metres (default: half the range resolution).
    #[serde(default)]
    pub spacing_m: Option<f64>,
    #[serde(default = "d_radar_range")]
    pub max_range_m: f64,
    /// Standard deviations of per-channel errors: gain dB, phase degrees, range metres.
    #[serde(default)]
    pub channel_errors: [f64; 3],
    /// When set, the manifest carries the radar's extrinsic as calibrated before the dataset
    /// was recorded (as `fusemap calibrate radar-lidar` does on a reflector rig): the truth
    /// moved by at most these metres and degrees. Without it the radar has only a hand guess.
    #[serde(default)]
    pub calibrated_extrinsic_error: Option<[f64; 2]>,
    /// Where a channel-calibration capture sees its lone corner reflector, radar frame
    /// (`radar/calibration.json`; none when absent).
    #[serde(default)]
    pub calibration_reflector: Option<[f64; 3]>,
}

fn d_snr() -> f64 {
    60.0
}
fn d_radar_fov() -> f64 {
    120.0
}
fn d_radar_range() -> f64 {
    8.0
}

impl RadarDef {
    /// The antenna layout.
    pub fn array(&self) -> Option<fusemap_core::radar::ArrayGeometry> {
        match self.array.as_str() {
            "custom" => Some(fusemap_core::radar::ArrayGeometry {
                tx: self.tx.iter().map(|&p| Point3::from(p)).collect(),
                rx: self.rx.iter().map(|&p| Point3::from(p)).collect(),
            }),
            name => crate::radar::arrays::named(name),
        }
    }
}

/// A synthetic-aperture scan: the radar moves in `steps` steps of `step_m` along `axis` (radar
/// frame) from where station `station` puts it: a rail (seed 001) or a vertical stage (seed 002).
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RadarScanDef {
    pub station: usize,
    pub axis: [f64; 3],
    pub step_m: f64,
    pub steps: usize,
}

/// A scene file.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    pub name: String,
    #[serde(default)]
    pub seed: u64,
    pub materials: Vec<MaterialDef>,
    pub room: Option<RoomDef>,
    #[serde(default)]
    pub boxes: Vec<BoxDef>,
    #[serde(default)]
    pub cylinders: Vec<CylinderDef>,
    #[serde(default)]
    pub corner_reflectors: Vec<ReflectorDef>,
    #[serde(default)]
    pub chessboards: Vec<ChessboardDef>,
    pub light: Option<LightDef>,
    pub lidar: Option<LidarDef>,
    pub camera: Option<CameraDef>,
    pub multispectral: Option<MultispectralDef>,
    #[serde(default)]
    pub stations: Vec<StationDef>,
    pub workbench: Option<WorkbenchDef>,
    pub radar: Option<RadarDef>,
    #[serde(default)]
    pub radar_scans: Vec<RadarScanDef>,
    pub odometry: Option<crate::radar::detections::OdometryDef>,
    /// Largest perturbation of the initial extrinsic guesses written to the manifest (as a
    /// hand measurement would be): metres and degrees.
    #[serde(default = "d_guess")]
    pub guess_max: [f64; 2],
}

fn d_guess() -> [f64; 2] {
    [0.10, 3.0]
}

/// `R_body_optical`: optical z = body x, optical x = -body y, optical y = -body z.
pub fn body_to_optical() -> Pose {
    let r = Rotation3::from_matrix_unchecked(nalgebra::Matrix3::new(
        0.0, 0.0, 1.0, -1.0, 0.0, 0.0, 0.0, -1.0, 0.0,
    ));
    Pose::from_parts(
        nalgebra::Translation3::identity(),
        UnitQuaternion::from_rotation_matrix(&r),
    )
}

impl StationDef {
    /// `T_map_head`: the platform pose turned by the turntable.
    pub fn head(&self) -> Pose {
        self.platform.pose() * Pose::rotation(Vector3::z() * self.turntable_deg.to_radians())
    }
}

impl Scene {
    /// Reads and checks a scene file.
    pub fn load(path: &Path) -> Result<Scene> {
        let file = path.display().to_string();
        let text =
            fusemap_core::regular_file::read_text(path).map_err(|e| SimError::scene(&file, e))?;
        Scene::parse(&text, &file)
    }

    /// Parses and checks scene text; `file` names it in errors.
    pub fn parse(text: &str, file: &str) -> Result<Scene> {
        let scene: Scene =
            toml::from_str(text).map_err(|e| SimError::scene(file, e.to_string()))?;
        scene.check(file)?;
        Ok(scene)
    }

    /// The material called `name`.
    pub fn material(&self, name: &str) -> Option<&MaterialDef> {
        self.materials.iter().find(|m| m.name == name)
    }

    fn check(&self, file: &str) -> Result<()> {
        let bad = |p: String| Err(SimError::scene(file, p));
        let lib = SpectralLibrary::bundled();
        let mut ids = BTreeSet::new();
        let mut names = BTreeSet::new();
        for m in &self.materials {
            if m.id == 0 || !ids.insert(m.id) {
                return bad(format!(
                    "material '{}': id {} is 0 or used twice",
                    m.name, m.id
                ));
            }
            if !names.insert(m.name.as_str()) {
                return bad(format!("material name '{}' is used twice", m.name));
            }
            if lib.samples(&m.class).is_none() && m.class != "glass" && m.class != "white" {
                return bad(format!(
                    "material '{}': unknown spectral class '{}'",
                    m.name, m.class
                ));
            }
            if m.albedo.iter().any(|a| !(0.0..=1.0).contains(a)) || m.roughness_mm < 0.0 {
                return bad(format!(
                    "material '{}': albedo must be in [0, 1] and roughness >= 0",
                    m.name
                ));
            }
            if let Some(r) = &m.radar
                && crate::radar_material::P2040::named(r).is_none()
            {
                return bad(format!(
                    "material '{}': unknown ITU-R P.2040 entry '{r}'",
                    m.name
                ));
            }
        }
        let known = |name: &str, what: &str| {
            if self.material(name).is_some() {
                Ok(())
            } else {
                Err(SimError::scene(
                    file,
                    format!("{what}: unknown material '{name}'"),
                ))
            }
        };
        let positive = |v: &[f64], what: &str| {
            if v.iter().all(|x| x.is_finite() && *x > 0.0) {
                Ok(())
            } else {
                Err(SimError::scene(
                    file,
                    format!("{what}: sizes must be positive, got {v:?}"),
                ))
            }
        };
        if let Some(room) = &self.room {
            positive(&room.size, "room")?;
            for m in [&room.floor, &room.ceiling, &room.walls] {
                known(m, "room")?;
            }
            for (i, r) in room.regions.iter().enumerate() {
                known(&r.material, &format!("region {i}"))?;
                let length = match r.wall.as_str() {
                    "x-" | "x+" => room.size[1],
                    "y-" | "y+" => room.size[0],
                    w => return bad(format!("region {i}: wall '{w}' is not x-, x+, y- or y+")),
                };
                let inside = |a: [f64; 2], max: f64| a[0] >= 0.0 && a[0] < a[1] && a[1] <= max;
                if !inside(r.u, length) || !inside(r.v, room.size[2]) {
                    return bad(format!(
                        "region {i}: u {:?} / v {:?} do not lie on the wall",
                        r.u, r.v
                    ));
                }
            }
        }
        for (i, b) in self.boxes.iter().enumerate() {
            known(&b.material, &format!("box {i}"))?;
            let d: Vec<f64> = (0..3).map(|k| b.max[k] - b.min[k]).collect();
            positive(&d, &format!("box {i}"))?;
        }
        for (i, c) in self.cylinders.iter().enumerate() {
            known(&c.material, &format!("cylinder {i}"))?;
            positive(&[c.radius, c.height], &format!("cylinder {i}"))?;
        }
        for (i, r) in self.corner_reflectors.iter().enumerate() {
            known(&r.material, &format!("corner reflector {i}"))?;
            positive(&[r.edge], &format!("corner reflector {i}"))?;
            if Vector3::from(r.facing).norm() < 1e-9 {
                return bad(format!("corner reflector {i}: 'facing' is a zero vector"));
            }
        }
        for (i, c) in self.chessboards.iter().enumerate() {
            positive(&[c.square], &format!("chessboard {i}"))?;
            if c.squares.iter().any(|&n| n < 2) {
                return bad(format!("chessboard {i}: needs at least 2 x 2 squares"));
            }
        }
        for (cam, what) in [
            (self.camera.as_ref(), "camera"),
            (
                self.multispectral.as_ref().map(|m| &m.camera),
                "multispectral",
            ),
        ] {
            if let Some(c) = cam {
                let m = c.model();
                if c.width == 0
                    || c.height == 0
                    || !(m.fx > 0.0 && m.fy > 0.0)
                    || m.distortion.iter().any(|d| !d.is_finite())
                {
                    return bad(format!(
                        "{what}: size and focal lengths must be positive, distortion finite"
                    ));
                }
            }
        }
        if let Some(ms) = &self.multispectral
            && (ms.camera.width % 3 != 0 || ms.camera.height % 3 != 0)
        {
            return bad(format!(
                "multispectral: {} x {} is not a whole number of 3 x 3 filter cells",
                ms.camera.width, ms.camera.height
            ));
        }
        if let Some(r) = &self.radar {
            let Some(array) = r.array() else {
                return bad(format!("radar: unknown array '{}'", r.array));
            };
            if array.tx.is_empty() || array.rx.is_empty() {
                return bad("radar: the array needs at least one TX and one RX".into());
            }
            r.chirp
                .validate()
                .map_err(|e| SimError::scene(file, format!("radar: {e}")))?;
            if r.chirp.samples % 2 != 0 {
                return bad("radar: the DCA1000 format needs an even number of samples".into());
            }
            positive(&[r.fov_deg, r.max_range_m], "radar")?;
        }
        for (i, sc) in self.radar_scans.iter().enumerate() {
            if self.radar.is_none() || sc.station >= self.stations.len() {
                return bad(format!(
                    "radar scan {i}: needs [radar] and an existing station"
                ));
            }
            positive(
                &[sc.step_m, sc.steps as f64, Vector3::from(sc.axis).norm()],
                &format!("radar scan {i}"),
            )?;
        }
        if let Some(o) = &self.odometry {
            o.check(self, file)?;
        }
        for (i, s) in self.stations.iter().enumerate() {
            let sensors = [
                (s.lidar, self.lidar.as_ref().map(|l| l.mount), "lidar"),
                (s.camera, self.camera.as_ref().map(|c| c.mount), "camera"),
                (
                    s.multispectral,
                    self.multispectral.as_ref().map(|m| m.camera.mount),
                    "multispectral",
                ),
            ];
            for (used, mount, name) in sensors {
                if !used {
                    continue;
                }
                let Some(mount) = mount else {
                    return bad(format!(
                        "station {i} records with the {name}, which the scene does not define"
                    ));
                };
                let p = s.head() * Point3::from(mount.translation);
                self.check_free(&p, file, &format!("station {i}: the {name}"))?;
            }
        }
        Ok(())
    }

    /// Refuses a sensor position outside the room or inside a box ("a camera inside a wall").
    fn check_free(&self, p: &Point3<f64>, file: &str, what: &str) -> Result<()> {
        if let Some(room) = &self.room
            && (0..3).any(|k| p[k] <= 0.0 || p[k] >= room.size[k])
        {
            return Err(SimError::scene(
                file,
                format!(
                    "{what} at {:?} is outside the room or inside a wall",
                    p.coords.as_slice()
                ),
            ));
        }
        if let Some(b) = self
            .boxes
            .iter()
            .find(|b| (0..3).all(|k| p[k] > b.min[k] && p[k] < b.max[k]))
        {
            return Err(SimError::scene(
                file,
                format!(
                    "{what} at {:?} is inside a '{}' box",
                    p.coords.as_slice(),
                    b.material
                ),
            ));
        }
        Ok(())
    }
}
