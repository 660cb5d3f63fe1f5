//! The sensor table: which sensor a map point came from.

use crate::{CoreError, Result};
use serde::{Deserialize, Serialize};

/// One sensor that contributed points.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sensor {
    pub id: u8,
    /// e.g. `lidar`, `radar`, `camera`, `multispectral`.
    pub name: String,
    /// The sensor's frame in the map's frame tree.
    pub frame: String,
}

/// Sensors by id; id 0 is `unknown` (points of no recorded origin).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "Vec<Sensor>", into = "Vec<Sensor>")]
pub struct SensorTable {
    sensors: Vec<Sensor>,
}

impl Default for SensorTable {
    fn default() -> Self {
        SensorTable {
            sensors: vec![Sensor {
                id: 0,
                name: "unknown".into(),
                frame: String::new(),
            }],
        }
    }
}

impl SensorTable {
    /// Adds a sensor; ids and names must be unique.
    pub fn add(&mut self, id: u8, name: &str, frame: &str) -> Result<()> {
        if self.get(id).is_some() || self.by_name(name).is_some() {
            return Err(CoreError::invalid(
                "sensor table",
                format!("sensor id {id} or name '{name}' is already used"),
            ));
        }
        self.sensors.push(Sensor {
            id,
            name: name.to_owned(),
            frame: frame.to_owned(),
        });
        self.sensors.sort_by_key(|s| s.id);
        Ok(())
    }

    /// A sensor by id.
    pub fn get(&self, id: u8) -> Option<&Sensor> {
        self.sensors.iter().find(|s| s.id == id)
    }

    /// A sensor by name.
    pub fn by_name(&self, name: &str) -> Option<&Sensor> {
        self.sensors.iter().find(|s| s.name == name)
    }

    /// All sensors by increasing id.
    pub fn iter(&self) -> impl Iterator<Item = &Sensor> {
        self.sensors.iter()
    }
}

impl TryFrom<Vec<Sensor>> for SensorTable {
    type Error = CoreError;
    fn try_from(list: Vec<Sensor>) -> Result<Self> {
        let mut table = SensorTable::default();
        for s in list.into_iter().filter(|s| s.id != 0) {
            table.add(s.id, &s.name, &s.frame)?;
        }
        Ok(table)
    }
}

impl From<SensorTable> for Vec<Sensor> {
    fn from(t: SensorTable) -> Self {
        t.sensors
    }
}
