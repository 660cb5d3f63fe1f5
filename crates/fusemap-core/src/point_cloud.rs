//! A columnar point cloud: positions plus named attribute columns of one scalar type each.

use crate::{CoreError, Result};

/// One attribute column. Every column of a cloud has one value per point.
#[derive(Debug, Clone, PartialEq)]
pub enum AttributeColumn {
    U8(Vec<u8>),
    U16(Vec<u16>),
    U32(Vec<u32>),
    I32(Vec<i32>),
    F32(Vec<f32>),
    F64(Vec<f64>),
}

impl AttributeColumn {
    /// Number of values.
    pub fn len(&self) -> usize {
        match self {
            AttributeColumn::U8(v) => v.len(),
            AttributeColumn::U16(v) => v.len(),
            AttributeColumn::U32(v) => v.len(),
            AttributeColumn::I32(v) => v.len(),
            AttributeColumn::F32(v) => v.len(),
            AttributeColumn::F64(v) => v.len(),
        }
    }

    /// True when the column holds no values.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Value `i` widened to f64 (`None` past the end).
    pub fn get_f64(&self, i: usize) -> Option<f64> {
        match self {
            AttributeColumn::U8(v) => v.get(i).map(|&x| f64::from(x)),
            AttributeColumn::U16(v) => v.get(i).map(|&x| f64::from(x)),
            AttributeColumn::U32(v) => v.get(i).map(|&x| f64::from(x)),
            AttributeColumn::I32(v) => v.get(i).map(|&x| f64::from(x)),
            AttributeColumn::F32(v) => v.get(i).map(|&x| f64::from(x)),
            AttributeColumn::F64(v) => v.get(i).copied(),
        }
    }

    /// The name of the scalar type, as in Rust (`u8`, `f32`, ...).
    pub fn type_name(&self) -> &'static str {
        match self {
            AttributeColumn::U8(_) => "u8",
            AttributeColumn::U16(_) => "u16",
            AttributeColumn::U32(_) => "u32",
            AttributeColumn::I32(_) => "i32",
            AttributeColumn::F32(_) => "f32",
            AttributeColumn::F64(_) => "f64",
        }
    }
}

/// Points of one sensor frame at one time, stored as a struct of arrays.
///
/// Construction checks that every column has as many values as there are positions, and that
/// column names are unique and not `x`, `y` or `z`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PointCloud {
    positions: Vec<[f32; 3]>,
    columns: Vec<(String, AttributeColumn)>,
    /// The frame the positions are expressed in.
    pub frame_id: String,
    /// Acquisition time in nanoseconds.
    pub stamp_ns: u64,
}

impl PointCloud {
    /// A cloud of positions only.
    pub fn new(positions: Vec<[f32; 3]>, frame_id: impl Into<String>, stamp_ns: u64) -> Self {
        PointCloud {
            positions,
            columns: Vec::new(),
            frame_id: frame_id.into(),
            stamp_ns,
        }
    }

    /// Adds a named column; refused when its length differs or the name is taken.
    pub fn add_column(&mut self, name: impl Into<String>, column: AttributeColumn) -> Result<()> {
        let name = name.into();
        if column.len() != self.positions.len() {
            return Err(CoreError::length(
                format!("column '{name}'"),
                column.len(),
                self.positions.len(),
            ));
        }
        if matches!(name.as_str(), "x" | "y" | "z") || self.column(&name).is_some() {
            return Err(CoreError::invalid(
                "point cloud",
                format!("column name '{name}' is already used"),
            ));
        }
        self.columns.push((name, column));
        Ok(())
    }

    /// Builder form of [`PointCloud::add_column`].
    pub fn with_column(mut self, name: impl Into<String>, column: AttributeColumn) -> Result<Self> {
        self.add_column(name, column)?;
        Ok(self)
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// True when the cloud has no points.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Positions in `frame_id`, metres.
    pub fn positions(&self) -> &[[f32; 3]] {
        &self.positions
    }

    /// The attribute columns in insertion order.
    pub fn columns(&self) -> &[(String, AttributeColumn)] {
        &self.columns
    }

    /// A column by name.
    pub fn column(&self, name: &str) -> Option<&AttributeColumn> {
        self.columns.iter().find(|(n, _)| n == name).map(|(_, c)| c)
    }

    /// Removes and returns a column by name.
    pub fn take_column(&mut self, name: &str) -> Option<AttributeColumn> {
        let i = self.columns.iter().position(|(n, _)| n == name)?;
        Some(self.columns.remove(i).1)
    }

    /// Splits the cloud into its positions and columns.
    pub fn into_parts(self) -> (Vec<[f32; 3]>, Vec<(String, AttributeColumn)>) {
        (self.positions, self.columns)
    }
}
