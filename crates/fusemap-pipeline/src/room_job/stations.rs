//! The dataset's LiDAR stations: each capture with a scan, its points in the LiDAR frame and
//! its first estimate of `T_map_head`. The map frame is the head frame of the first station.
//! A station's head pose comes from the dataset's `station_poses` file (TUM, one head pose a
//! capture stamp, e.g. from a survey or odometry) when it has one, else from the turntable
//! angle: the head turns about its own z axis between captures. Captures without a LiDAR
//! scan (a radar-only position) are placed the same way.

use crate::{PipelineError, Result};
use fusemap_core::Pose;
use fusemap_io::manifest::DatasetManifest;
use nalgebra::{UnitQuaternion, Vector3};
use std::path::Path;

/// One LiDAR station.
#[derive(Debug, Clone)]
pub struct Station {
    /// The capture's index in the manifest and its station number.
    pub capture: usize,
    pub station: usize,
    pub stamp_ns: u64,
    /// Points in the LiDAR frame.
    pub points: Vec<[f32; 3]>,
    pub t_map_head: Pose,
}

/// The stations and the LiDAR's mounting on the head.
#[derive(Debug, Clone)]
pub struct Stations {
    pub t_head_lidar: Pose,
    pub stations: Vec<Station>,
    /// `T_map_head` of every capture of the manifest, from the survey or the turntable (the
    /// LiDAR stations' own poses, refined by registration, are in `stations`).
    pub capture_heads: Vec<Pose>,
}

impl Stations {
    /// `T_map_head` of capture `capture`: its LiDAR station's pose when it has one, else its
    /// surveyed (or turntable) pose.
    pub fn t_map_head_of(&self, capture: usize) -> Option<Pose> {
        match self.stations.iter().find(|s| s.capture == capture) {
            Some(s) => Some(s.t_map_head),
            None => self.capture_heads.get(capture).copied(),
        }
    }

    /// `T_map_lidar` of station `k`.
    pub fn t_map_lidar(&self, k: usize) -> Pose {
        self.stations[k].t_map_head * self.t_head_lidar
    }

    /// All points of all stations in the map frame, and each point's station index.
    pub fn merged(&self) -> (Vec<[f32; 3]>, Vec<u8>) {
        let n = self.stations.iter().map(|s| s.points.len()).sum();
        let (mut points, mut station) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for (k, s) in self.stations.iter().enumerate() {
            let t = self.t_map_lidar(k).cast::<f32>();
            points.extend(s.points.iter().map(|p| {
                let q = t * nalgebra::Point3::from(*p);
                [q.x, q.y, q.z]
            }));
            station.extend(std::iter::repeat_n(k as u8, s.points.len()));
        }
        (points, station)
    }
}

/// Reads every capture's LiDAR scan. Fails when the dataset has no LiDAR, no scan, more than
/// 255 stations, or a scan that does not read.
pub fn load_stations(root: &Path, m: &DatasetManifest) -> Result<Stations> {
    let invalid = |what: String| PipelineError::Invalid(format!("{}: {what}", root.display()));
    let lidar = m
        .sensors
        .iter()
        .find(|s| s.kind == "lidar")
        .ok_or_else(|| invalid("the dataset has no lidar sensor".into()))?;
    let t_head_lidar = lidar
        .extrinsic
        .or(lidar.initial_guess)
        .and_then(|r| r.to_pose())
        .ok_or_else(|| invalid(format!("sensor {}: no usable extrinsic", lidar.name)))?;
    let surveyed = match m.files.get("station_poses") {
        Some(rel) => Some(fusemap_io::tum::read_tum(&root.join(rel))?),
        None => None,
    };
    let scans: Vec<(usize, &fusemap_io::manifest::CaptureEntry, &String)> = m
        .captures
        .iter()
        .enumerate()
        .filter_map(|(i, c)| Some((i, c, c.files.get("lidar")?)))
        .collect();
    let Some(&(_, first, _)) = scans.first() else {
        return Err(invalid("no capture has a lidar scan".into()));
    };
    if scans.len() > usize::from(u8::MAX) {
        return Err(invalid(format!(
            "{} lidar stations (at most 255)",
            scans.len()
        )));
    }
    let head_of = |c: &fusemap_io::manifest::CaptureEntry| match &surveyed {
        Some(t) => {
            let at = |stamp| {
                t.interpolate(stamp)
                    .map_err(|e| invalid(format!("station_poses at capture stamp {stamp}: {e}")))
            };
            Ok(at(first.stamp_ns)?.inverse() * at(c.stamp_ns)?)
        }
        None => Ok(Pose::from_parts(
            Vector3::zeros().into(),
            UnitQuaternion::from_axis_angle(
                &Vector3::z_axis(),
                (c.turntable_deg - first.turntable_deg).to_radians(),
            ),
        )),
    };
    let capture_heads = m.captures.iter().map(head_of).collect::<Result<Vec<_>>>()?;
    let mut stations = Vec::with_capacity(scans.len());
    for (capture, c, rel) in scans {
        let cloud = fusemap_io::read_cloud(&root.join(rel))?;
        stations.push(Station {
            capture,
            station: c.station,
            stamp_ns: c.stamp_ns,
            points: cloud.positions().to_vec(),
            t_map_head: capture_heads[capture],
        });
    }
    Ok(Stations {
        t_head_lidar,
        stations,
        capture_heads,
    })
}
