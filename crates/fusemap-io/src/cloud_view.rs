//! A borrowed, column-by-column view of points for the PLY and PCD writers, so a map's columns
//! are written straight from where they live, without first copying them into a
//! [`PointCloud`].

use crate::scalar::Scalar;
use fusemap_core::labelled_map::columns;
use fusemap_core::{AttributeColumn, MapPoints, PointCloud};

/// One column, borrowed.
#[derive(Debug, Clone, Copy)]
pub enum ColumnRef<'a> {
    /// A whole attribute column.
    Column(&'a AttributeColumn),
    U8(&'a [u8]),
    U16(&'a [u16]),
    F32(&'a [f32]),
    /// Lane `k` of a three-lane u8 column (a colour channel).
    U8Lane(&'a [[u8; 3]], usize),
    /// Lane `k` of a three-lane f32 column (a normal component).
    F32Lane(&'a [[f32; 3]], usize),
    /// PCL's packed colour: `0x00RRGGBB` in the bits of an f32, from three u8 columns.
    PackedRgb(&'a [ColumnRef<'a>; 3]),
}

impl<'a> ColumnRef<'a> {
    /// The same column with u8, u16 and f32 attribute columns turned into plain slices, so the
    /// accessors below match each type once.
    fn plain(self) -> ColumnRef<'a> {
        match self {
            ColumnRef::Column(AttributeColumn::U8(v)) => ColumnRef::U8(v),
            ColumnRef::Column(AttributeColumn::U16(v)) => ColumnRef::U16(v),
            ColumnRef::Column(AttributeColumn::F32(v)) => ColumnRef::F32(v),
            other => other,
        }
    }

    /// The scalar type the column is written as.
    pub(crate) fn scalar(&self) -> Scalar {
        match self {
            ColumnRef::Column(c) => Scalar::of_column(c),
            ColumnRef::U8(_) | ColumnRef::U8Lane(..) => Scalar::U8,
            ColumnRef::U16(_) => Scalar::U16,
            ColumnRef::F32(_) | ColumnRef::F32Lane(..) | ColumnRef::PackedRgb(_) => Scalar::F32,
        }
    }

    /// Value `i` as a u8, for columns of that type (0 otherwise).
    fn u8_at(&self, i: usize) -> u8 {
        match self.plain() {
            ColumnRef::U8(v) => v[i],
            ColumnRef::U8Lane(v, k) => v[i][k],
            _ => 0,
        }
    }

    /// Appends value `i` as little-endian bytes.
    pub(crate) fn put_le(&self, i: usize, out: &mut Vec<u8>) {
        match self.plain() {
            ColumnRef::U8(v) => out.push(v[i]),
            ColumnRef::U16(v) => out.extend_from_slice(&v[i].to_le_bytes()),
            ColumnRef::F32(v) => out.extend_from_slice(&v[i].to_le_bytes()),
            ColumnRef::Column(AttributeColumn::U32(v)) => {
                out.extend_from_slice(&v[i].to_le_bytes())
            }
            ColumnRef::Column(AttributeColumn::I32(v)) => {
                out.extend_from_slice(&v[i].to_le_bytes())
            }
            ColumnRef::Column(AttributeColumn::F64(v)) => {
                out.extend_from_slice(&v[i].to_le_bytes())
            }
            ColumnRef::Column(_) => {}
            ColumnRef::U8Lane(v, k) => out.push(v[i][k]),
            ColumnRef::F32Lane(v, k) => out.extend_from_slice(&v[i][k].to_le_bytes()),
            ColumnRef::PackedRgb(_) => out.extend_from_slice(&self.packed(i).to_le_bytes()),
        }
    }

    fn packed(&self, i: usize) -> f32 {
        match self {
            ColumnRef::PackedRgb([r, g, b]) => f32::from_bits(
                (u32::from(r.u8_at(i)) << 16)
                    | (u32::from(g.u8_at(i)) << 8)
                    | u32::from(b.u8_at(i)),
            ),
            _ => 0.0,
        }
    }

    /// Value `i` as text that parses back to the same value (NaN as `nan`).
    pub(crate) fn text(&self, i: usize) -> String {
        let float = |v: f64, shortest: String| {
            if v.is_nan() {
                "nan".to_owned()
            } else {
                shortest
            }
        };
        match self.plain() {
            ColumnRef::U8(v) => v[i].to_string(),
            ColumnRef::U16(v) => v[i].to_string(),
            ColumnRef::F32(v) => float(f64::from(v[i]), v[i].to_string()),
            ColumnRef::Column(AttributeColumn::U32(v)) => v[i].to_string(),
            ColumnRef::Column(AttributeColumn::I32(v)) => v[i].to_string(),
            ColumnRef::Column(AttributeColumn::F64(v)) => float(v[i], v[i].to_string()),
            ColumnRef::Column(_) => String::new(),
            ColumnRef::U8Lane(v, k) => v[i][k].to_string(),
            ColumnRef::F32Lane(v, k) => float(f64::from(v[i][k]), v[i][k].to_string()),
            // The packed bits are usually a denormal; Rust prints every digit, so it round-trips.
            ColumnRef::PackedRgb(_) => self.packed(i).to_string(),
        }
    }
}

/// Positions and named columns of equal length, borrowed from a cloud or a map.
#[derive(Debug, Clone)]
pub struct CloudView<'a> {
    pub positions: &'a [[f32; 3]],
    pub columns: Vec<(&'a str, ColumnRef<'a>)>,
    pub frame_id: &'a str,
    pub stamp_ns: u64,
}

impl<'a> From<&'a PointCloud> for CloudView<'a> {
    fn from(c: &'a PointCloud) -> Self {
        CloudView {
            positions: c.positions(),
            columns: c
                .columns()
                .iter()
                .map(|(n, col)| (n.as_str(), ColumnRef::Column(col)))
                .collect(),
            frame_id: &c.frame_id,
            stamp_ns: c.stamp_ns,
        }
    }
}

impl<'a> CloudView<'a> {
    /// The map's points with the column names of [`columns`], as
    /// [`MapPoints::to_point_cloud`] would name them, without copying.
    pub fn of_map(p: &'a MapPoints, frame_id: &'a str, stamp_ns: u64) -> Self {
        let mut cols = vec![
            (columns::RED, ColumnRef::U8Lane(p.rgb(), 0)),
            (columns::GREEN, ColumnRef::U8Lane(p.rgb(), 1)),
            (columns::BLUE, ColumnRef::U8Lane(p.rgb(), 2)),
            (columns::MATERIAL, ColumnRef::U16(p.material())),
            (columns::CONFIDENCE, ColumnRef::F32(p.confidence())),
            (columns::INTENSITY, ColumnRef::F32(p.intensity())),
            (columns::INCIDENCE, ColumnRef::F32(p.incidence())),
            (columns::SENSOR, ColumnRef::U8(p.sensor())),
        ];
        if let Some(n) = p.normals() {
            for (k, name) in columns::NORMAL.iter().enumerate() {
                cols.push((name, ColumnRef::F32Lane(n, k)));
            }
        }
        CloudView {
            positions: p.positions(),
            columns: cols,
            frame_id,
            stamp_ns,
        }
    }

    /// The column called `name`.
    pub fn column(&self, name: &str) -> Option<&ColumnRef<'a>> {
        self.columns
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, c)| c)
    }

    /// Bytes of one row: 12 for the position plus each column's scalar size.
    pub(crate) fn row_bytes(&self) -> usize {
        12 + self
            .columns
            .iter()
            .map(|(_, c)| c.scalar().size())
            .sum::<usize>()
    }

    /// Row `i` as little-endian bytes appended to `out`.
    pub(crate) fn put_row_le(&self, i: usize, out: &mut Vec<u8>) {
        out.extend_from_slice(bytemuck::cast_slice(&self.positions[i]));
        for (_, c) in &self.columns {
            c.put_le(i, out);
        }
    }

    /// Row `i` as one line of space-separated text, newline included.
    pub(crate) fn row_text(&self, i: usize) -> String {
        let p = self.positions[i];
        let mut line = format!("{} {} {}", p[0], p[1], p[2]);
        for (_, c) in &self.columns {
            line.push(' ');
            line += &c.text(i);
        }
        line.push('\n');
        line
    }
}
