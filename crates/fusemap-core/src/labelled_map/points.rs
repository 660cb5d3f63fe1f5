//! The point columns of the labelled map and their conversion to a generic [`PointCloud`].

use crate::{AttributeColumn, CoreError, PointCloud, Result};

/// Column names used when map points travel as a generic [`PointCloud`] (PLY, PCD, MCAP fields).
pub mod columns {
    pub const RED: &str = "red";
    pub const GREEN: &str = "green";
    pub const BLUE: &str = "blue";
    pub const MATERIAL: &str = "material";
    pub const CONFIDENCE: &str = "confidence";
    pub const INTENSITY: &str = "intensity";
    pub const INCIDENCE: &str = "incidence";
    pub const SENSOR: &str = "sensor";
    pub const NORMAL: [&str; 3] = ["normal_x", "normal_y", "normal_z"];
}

/// One map point, for building maps point by point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapPoint {
    /// Metres, in the map frame.
    pub position: [f32; 3],
    pub rgb: [u8; 3],
    /// Id into the map's material table (0 = unknown).
    pub material: u16,
    /// Classifier confidence in `[0, 1]`.
    pub confidence: f32,
    /// Linear radar intensity, `>= 0`; NaN where the radar saw no return.
    pub intensity: f32,
    /// Angle between the surface normal and the sensor ray, radians in `[0, pi/2]`; NaN unknown.
    pub incidence: f32,
    /// Id into the map's sensor table.
    pub sensor: u8,
    /// Unit surface normal, when the map carries normals.
    pub normal: Option<[f32; 3]>,
}

impl Default for MapPoint {
    fn default() -> Self {
        MapPoint {
            position: [0.0; 3],
            rgb: [128, 128, 128],
            material: 0,
            confidence: 0.0,
            intensity: f32::NAN,
            incidence: f32::NAN,
            sensor: 0,
            normal: None,
        }
    }
}

/// The map's points as a struct of arrays with the fixed schema of the design.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MapPoints {
    positions: Vec<[f32; 3]>,
    rgb: Vec<[u8; 3]>,
    material: Vec<u16>,
    confidence: Vec<f32>,
    intensity: Vec<f32>,
    incidence: Vec<f32>,
    sensor: Vec<u8>,
    normals: Option<Vec<[f32; 3]>>,
}

/// Tolerance on `|n| = 1` for stored normals (f32 round-off of a normalised vector is ~1e-7).
const UNIT_TOLERANCE: f32 = 1e-3;

macro_rules! column_accessors {
    ($($name:ident, $name_mut:ident: $ty:ty;)*) => {$(
        #[doc = concat!("The `", stringify!($name), "` column.")]
        pub fn $name(&self) -> &[$ty] { &self.$name }
        #[doc = concat!("The `", stringify!($name), "` column, mutable (re-validate the map after editing).")]
        pub fn $name_mut(&mut self) -> &mut [$ty] { &mut self.$name }
    )*};
}

impl MapPoints {
    /// Points from whole columns. Lengths must agree and every value must be in range.
    #[allow(clippy::too_many_arguments)]
    pub fn from_columns(
        positions: Vec<[f32; 3]>,
        rgb: Vec<[u8; 3]>,
        material: Vec<u16>,
        confidence: Vec<f32>,
        intensity: Vec<f32>,
        incidence: Vec<f32>,
        sensor: Vec<u8>,
        normals: Option<Vec<[f32; 3]>>,
        source: &str,
    ) -> Result<Self> {
        let p = MapPoints {
            positions,
            rgb,
            material,
            confidence,
            intensity,
            incidence,
            sensor,
            normals,
        };
        p.validate(source)?;
        Ok(p)
    }

    /// Points with positions only: grey, unknown material, no radar return, unknown sensor.
    pub fn from_positions(positions: Vec<[f32; 3]>, source: &str) -> Result<Self> {
        let n = positions.len();
        Self::from_columns(
            positions,
            vec![[128; 3]; n],
            vec![0; n],
            vec![0.0; n],
            vec![f32::NAN; n],
            vec![f32::NAN; n],
            vec![0; n],
            None,
            source,
        )
    }

    /// Appends one point after checking it. The first point decides whether normals are kept.
    pub fn push(&mut self, p: MapPoint) -> Result<()> {
        let index = self.len();
        check_point(&p, index, "map point")?;
        match (&mut self.normals, p.normal) {
            (Some(ns), Some(n)) => ns.push(n),
            (None, None) => {}
            (None, Some(n)) if index == 0 => self.normals = Some(vec![n]),
            _ => {
                return Err(CoreError::invalid(
                    "map point",
                    format!("point {index}: every point or none must carry a normal"),
                ));
            }
        }
        self.positions.push(p.position);
        self.rgb.push(p.rgb);
        self.material.push(p.material);
        self.confidence.push(p.confidence);
        self.intensity.push(p.intensity);
        self.incidence.push(p.incidence);
        self.sensor.push(p.sensor);
        Ok(())
    }

    /// Reserves room for `additional` more points.
    pub fn reserve(&mut self, additional: usize) {
        self.positions.reserve(additional);
        self.rgb.reserve(additional);
        self.material.reserve(additional);
        self.confidence.reserve(additional);
        self.intensity.reserve(additional);
        self.incidence.reserve(additional);
        self.sensor.reserve(additional);
        if let Some(n) = &mut self.normals {
            n.reserve(additional);
        }
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// True when there are no points.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    column_accessors! {
        positions, positions_mut: [f32; 3];
        rgb, rgb_mut: [u8; 3];
        material, material_mut: u16;
        confidence, confidence_mut: f32;
        intensity, intensity_mut: f32;
        incidence, incidence_mut: f32;
        sensor, sensor_mut: u8;
    }

    /// Unit normals, when the map carries them.
    pub fn normals(&self) -> Option<&[[f32; 3]]> {
        self.normals.as_deref()
    }

    /// The normals, to change in place (they must stay unit vectors; `validate` checks).
    pub fn normals_mut(&mut self) -> Option<&mut [[f32; 3]]> {
        self.normals.as_deref_mut()
    }

    /// Point `i` as a [`MapPoint`].
    pub fn get(&self, i: usize) -> Option<MapPoint> {
        Some(MapPoint {
            position: *self.positions.get(i)?,
            rgb: self.rgb[i],
            material: self.material[i],
            confidence: self.confidence[i],
            intensity: self.intensity[i],
            incidence: self.incidence[i],
            sensor: self.sensor[i],
            normal: self.normals.as_ref().map(|n| n[i]),
        })
    }

    /// Checks column lengths and value ranges; `source` names the input in the error.
    pub fn validate(&self, source: &str) -> Result<()> {
        let n = self.positions.len();
        let lengths = [
            ("rgb", self.rgb.len()),
            ("material", self.material.len()),
            ("confidence", self.confidence.len()),
            ("intensity", self.intensity.len()),
            ("incidence", self.incidence.len()),
            ("sensor", self.sensor.len()),
            ("normal", self.normals.as_ref().map_or(n, Vec::len)),
        ];
        if let Some((name, len)) = lengths.iter().find(|(_, len)| *len != n) {
            return Err(CoreError::length(
                format!("{source}: column '{name}'"),
                *len,
                n,
            ));
        }
        (0..n).try_for_each(|i| self.get(i).map_or(Ok(()), |p| check_point(&p, i, source)))
    }

    /// The points as a generic cloud in `frame_id`, columns named as in [`columns`].
    pub fn to_point_cloud(&self, frame_id: &str, stamp_ns: u64) -> PointCloud {
        let channel = |k: usize| self.rgb.iter().map(|c| c[k]).collect::<Vec<u8>>();
        let mut cols = vec![
            (columns::RED, AttributeColumn::U8(channel(0))),
            (columns::GREEN, AttributeColumn::U8(channel(1))),
            (columns::BLUE, AttributeColumn::U8(channel(2))),
            (
                columns::MATERIAL,
                AttributeColumn::U16(self.material.clone()),
            ),
            (
                columns::CONFIDENCE,
                AttributeColumn::F32(self.confidence.clone()),
            ),
            (
                columns::INTENSITY,
                AttributeColumn::F32(self.intensity.clone()),
            ),
            (
                columns::INCIDENCE,
                AttributeColumn::F32(self.incidence.clone()),
            ),
            (columns::SENSOR, AttributeColumn::U8(self.sensor.clone())),
        ];
        if let Some(ns) = &self.normals {
            for (k, name) in columns::NORMAL.iter().enumerate() {
                cols.push((
                    name,
                    AttributeColumn::F32(ns.iter().map(|v| v[k]).collect()),
                ));
            }
        }
        let mut cloud = PointCloud::new(self.positions.clone(), frame_id, stamp_ns);
        for (name, col) in cols {
            // Names are distinct and lengths equal by construction.
            let _ = cloud.add_column(name, col);
        }
        cloud
    }

    /// Map points from a generic cloud. Columns named as in [`columns`] fill the map schema
    /// (any numeric type is accepted; integer columns must hold integers in range); missing
    /// columns take the defaults of [`MapPoint::default`].
    pub fn from_point_cloud(cloud: &PointCloud, source: &str) -> Result<Self> {
        let n = cloud.len();
        let f32_col = |name: &str, default: f32| -> Vec<f32> {
            cloud.column(name).map_or_else(
                || vec![default; n],
                |c| (0..n).map(|i| c.get_f64(i).unwrap_or(0.0) as f32).collect(),
            )
        };
        let int_col = |name: &str, max: f64| -> Result<Option<Vec<f64>>> {
            let Some(c) = cloud.column(name) else {
                return Ok(None);
            };
            let v: Vec<f64> = (0..n).map(|i| c.get_f64(i).unwrap_or(0.0)).collect();
            if let Some(i) = v
                .iter()
                .position(|x| !(x.fract() == 0.0 && (0.0..=max).contains(x)))
            {
                return Err(CoreError::invalid(
                    source,
                    format!(
                        "point {i}: '{name}' = {} is not an integer in 0..={max}",
                        v[i]
                    ),
                ));
            }
            Ok(Some(v))
        };
        let rgb = match (
            int_col(columns::RED, 255.0)?,
            int_col(columns::GREEN, 255.0)?,
            int_col(columns::BLUE, 255.0)?,
        ) {
            (Some(r), Some(g), Some(b)) => (0..n)
                .map(|i| [r[i] as u8, g[i] as u8, b[i] as u8])
                .collect(),
            _ => vec![[128; 3]; n],
        };
        let material = int_col(columns::MATERIAL, f64::from(u16::MAX))?
            .map_or_else(|| vec![0; n], |v| v.iter().map(|&x| x as u16).collect());
        let sensor = int_col(columns::SENSOR, 255.0)?
            .map_or_else(|| vec![0; n], |v| v.iter().map(|&x| x as u8).collect());
        let normals = if columns::NORMAL.iter().all(|c| cloud.column(c).is_some()) {
            let [x, y, z] = columns::NORMAL.map(|c| f32_col(c, 0.0));
            Some((0..n).map(|i| [x[i], y[i], z[i]]).collect())
        } else {
            None
        };
        Self::from_columns(
            cloud.positions().to_vec(),
            rgb,
            material,
            f32_col(columns::CONFIDENCE, 0.0),
            f32_col(columns::INTENSITY, f32::NAN),
            f32_col(columns::INCIDENCE, f32::NAN),
            sensor,
            normals,
            source,
        )
    }
}

fn check_point(p: &MapPoint, i: usize, source: &str) -> Result<()> {
    let bad = |problem: String| Err(CoreError::invalid(source, format!("point {i}: {problem}")));
    if p.position.iter().any(|c| !c.is_finite()) {
        return bad(format!("position {:?} is not finite", p.position));
    }
    if !(0.0..=1.0).contains(&p.confidence) {
        return bad(format!("confidence {} is outside [0, 1]", p.confidence));
    }
    if p.intensity < 0.0 || p.intensity.is_infinite() {
        return bad(format!(
            "radar intensity {} must be >= 0 and finite, or NaN for no return",
            p.intensity
        ));
    }
    if !p.incidence.is_nan() && !(0.0..=std::f32::consts::FRAC_PI_2 + 1e-4).contains(&p.incidence) {
        return bad(format!(
            "incidence {} rad is outside [0, pi/2]",
            p.incidence
        ));
    }
    if let Some(n) = p.normal {
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        if len.is_nan() || (len - 1.0).abs() > UNIT_TOLERANCE {
            return bad(format!("normal {n:?} is not a unit vector"));
        }
    }
    Ok(())
}
