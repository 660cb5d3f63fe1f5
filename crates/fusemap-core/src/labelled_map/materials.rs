//! The material table: id, name and display colour of every material a map uses.

use crate::{CoreError, Result};
use serde::{Deserialize, Serialize};

/// One material class.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Material {
    pub id: u16,
    pub name: String,
    /// sRGB display colour used for meshes and material views.
    pub colour: [u8; 3],
}

/// Materials by id. Id 0 is always `unknown` and cannot be replaced.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "Vec<Material>", into = "Vec<Material>")]
pub struct MaterialTable {
    materials: Vec<Material>,
}

impl Default for MaterialTable {
    fn default() -> Self {
        MaterialTable {
            materials: vec![Material {
                id: 0,
                name: "unknown".into(),
                colour: [128, 128, 128],
            }],
        }
    }
}

impl MaterialTable {
    /// Adds a material; ids and names must be unique.
    pub fn add(&mut self, id: u16, name: &str, colour: [u8; 3]) -> Result<()> {
        if self.contains(id) {
            return Err(CoreError::invalid(
                "material table",
                format!("material id {id} is already used"),
            ));
        }
        if self.by_name(name).is_some() {
            return Err(CoreError::invalid(
                "material table",
                format!("material name '{name}' is already used"),
            ));
        }
        self.materials.push(Material {
            id,
            name: name.to_owned(),
            colour,
        });
        self.materials.sort_by_key(|m| m.id);
        Ok(())
    }

    /// True when the id is in the table.
    pub fn contains(&self, id: u16) -> bool {
        self.get(id).is_some()
    }

    /// A material by id.
    pub fn get(&self, id: u16) -> Option<&Material> {
        self.materials
            .binary_search_by_key(&id, |m| m.id)
            .ok()
            .map(|i| &self.materials[i])
    }

    /// A material by name.
    pub fn by_name(&self, name: &str) -> Option<&Material> {
        self.materials.iter().find(|m| m.name == name)
    }

    /// All materials, by increasing id.
    pub fn iter(&self) -> impl Iterator<Item = &Material> {
        self.materials.iter()
    }

    /// Number of materials, `unknown` included.
    pub fn len(&self) -> usize {
        self.materials.len()
    }

    /// Never true: `unknown` is always present.
    pub fn is_empty(&self) -> bool {
        self.materials.is_empty()
    }

    /// Display colour of a material (grey for ids not in the table).
    pub fn colour(&self, id: u16) -> [u8; 3] {
        self.get(id).map_or([128, 128, 128], |m| m.colour)
    }
}

impl TryFrom<Vec<Material>> for MaterialTable {
    type Error = CoreError;
    fn try_from(list: Vec<Material>) -> Result<Self> {
        let mut table = MaterialTable::default();
        for m in list.into_iter().filter(|m| m.id != 0) {
            table.add(m.id, &m.name, m.colour)?;
        }
        Ok(table)
    }
}

impl From<MaterialTable> for Vec<Material> {
    fn from(t: MaterialTable) -> Self {
        t.materials
    }
}
