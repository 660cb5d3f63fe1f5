//! Scalar types shared by the PLY and PCD codecs, and typed column building from raw bytes or
//! text.

use fusemap_core::AttributeColumn;

/// A scalar type as PLY and PCD declare it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    /// Bytes per value.
    pub fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    /// The type a column is written as.
    pub fn of_column(col: &AttributeColumn) -> Scalar {
        match col {
            AttributeColumn::U8(_) => Scalar::U8,
            AttributeColumn::U16(_) => Scalar::U16,
            AttributeColumn::U32(_) => Scalar::U32,
            AttributeColumn::I32(_) => Scalar::I32,
            AttributeColumn::F32(_) => Scalar::F32,
            AttributeColumn::F64(_) => Scalar::F64,
        }
    }

    /// Decodes one value widened to f64 (for positions and for sizes already checked).
    pub fn decode_f64(self, b: &[u8], big_endian: bool) -> f64 {
        macro_rules! num {
            ($t:ty) => {{
                let mut a = [0u8; std::mem::size_of::<$t>()];
                a.copy_from_slice(&b[..std::mem::size_of::<$t>()]);
                if big_endian {
                    <$t>::from_be_bytes(a) as f64
                } else {
                    <$t>::from_le_bytes(a) as f64
                }
            }};
        }
        match self {
            Scalar::I8 => num!(i8),
            Scalar::U8 => num!(u8),
            Scalar::I16 => num!(i16),
            Scalar::U16 => num!(u16),
            Scalar::I32 => num!(i32),
            Scalar::U32 => num!(u32),
            Scalar::F32 => num!(f32),
            Scalar::F64 => num!(f64),
        }
    }
}

/// Accumulates one column of values of a declared scalar type.
pub(crate) struct ColumnBuilder {
    scalar: Scalar,
    column: AttributeColumn,
}

impl ColumnBuilder {
    /// An empty column for values of `scalar` (signed integers are kept as i32).
    pub fn new(scalar: Scalar, capacity: usize) -> Self {
        let column = match scalar {
            Scalar::U8 => AttributeColumn::U8(Vec::with_capacity(capacity)),
            Scalar::U16 => AttributeColumn::U16(Vec::with_capacity(capacity)),
            Scalar::U32 => AttributeColumn::U32(Vec::with_capacity(capacity)),
            Scalar::I8 | Scalar::I16 | Scalar::I32 => {
                AttributeColumn::I32(Vec::with_capacity(capacity))
            }
            Scalar::F32 => AttributeColumn::F32(Vec::with_capacity(capacity)),
            Scalar::F64 => AttributeColumn::F64(Vec::with_capacity(capacity)),
        };
        ColumnBuilder { scalar, column }
    }

    /// Appends a value from its bytes (`b.len() >= scalar.size()`, checked by the caller).
    pub fn push_bytes(&mut self, b: &[u8], big_endian: bool) {
        let v = self.scalar.decode_f64(b, big_endian);
        self.push_f64(v);
    }

    /// Appends a value written as text; `None` when it does not parse as the declared type.
    pub fn push_text(&mut self, token: &str) -> Option<()> {
        let v = match self.scalar {
            Scalar::F32 | Scalar::F64 => token.parse::<f64>().ok()?,
            Scalar::I8 | Scalar::I16 | Scalar::I32 => f64::from(token.parse::<i32>().ok()?),
            Scalar::U8 => f64::from(token.parse::<u8>().ok()?),
            Scalar::U16 => f64::from(token.parse::<u16>().ok()?),
            Scalar::U32 => f64::from(token.parse::<u32>().ok()?),
        };
        self.push_f64(v);
        Some(())
    }

    // Values arrive already in the range of the declared type, so the casts are exact
    // (f32 text parsed through f64 rounds to the nearest f32, as a direct f32 parse does).
    fn push_f64(&mut self, v: f64) {
        match &mut self.column {
            AttributeColumn::U8(c) => c.push(v as u8),
            AttributeColumn::U16(c) => c.push(v as u16),
            AttributeColumn::U32(c) => c.push(v as u32),
            AttributeColumn::I32(c) => c.push(v as i32),
            AttributeColumn::F32(c) => c.push(v as f32),
            AttributeColumn::F64(c) => c.push(v),
        }
    }

    /// The finished column.
    pub fn finish(self) -> AttributeColumn {
        self.column
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bytes_and_text_decode_to_the_declared_type() {
        let mut b = ColumnBuilder::new(Scalar::I16, 2);
        b.push_bytes(&(-300i16).to_be_bytes(), true);
        b.push_text("17").unwrap();
        assert!(b.push_text("1.5").is_none());
        assert_eq!(b.finish(), AttributeColumn::I32(vec![-300, 17]));
        let mut f = ColumnBuilder::new(Scalar::F32, 1);
        f.push_text("nan").unwrap();
        assert!(matches!(f.finish(), AttributeColumn::F32(v) if v[0].is_nan()));
    }
}
