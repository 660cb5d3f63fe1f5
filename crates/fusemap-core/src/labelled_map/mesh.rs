//! A triangle mesh of the room surfaces with a material per vertex.

use crate::{CoreError, Result};

/// Vertices in the map frame, counter-clockwise triangles (outward normals), a material id
/// per vertex.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Mesh {
    pub vertices: Vec<[f32; 3]>,
    pub triangles: Vec<[u32; 3]>,
    pub material: Vec<u16>,
}

impl Mesh {
    /// Checks lengths, finite vertices and index range; `source` names the input.
    pub fn validate(&self, source: &str) -> Result<()> {
        if self.material.len() != self.vertices.len() {
            return Err(CoreError::length(
                format!("{source}: mesh material column"),
                self.material.len(),
                self.vertices.len(),
            ));
        }
        if let Some(i) = self
            .vertices
            .iter()
            .position(|v| v.iter().any(|c| !c.is_finite()))
        {
            return Err(CoreError::invalid(
                source,
                format!("mesh vertex {i} is not finite"),
            ));
        }
        let n = self.vertices.len() as u64;
        if let Some(i) = self
            .triangles
            .iter()
            .position(|t| t.iter().any(|&k| u64::from(k) >= n))
        {
            return Err(CoreError::invalid(
                source,
                format!("mesh triangle {i} indexes past the {n} vertices"),
            ));
        }
        Ok(())
    }
}
