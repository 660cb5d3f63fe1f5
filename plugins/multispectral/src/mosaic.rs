//! The multispectral filter array (MSFA) of a snapshot camera: a `p x p` cell of band filters
//! repeated over the sensor. The camera description lists, row-major over the cell, which band
//! each offset carries (fusemap's manifest `mosaic`; the 9-band camera's is `0..9`, band `k` at
//! `(row % 3, col % 3) = (k / 3, k % 3)`).

use fusemap_core::{CoreError, Result};

/// A square filter-array cell.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Mosaic {
    period: usize,
    /// Band at each cell offset, row-major.
    bands: Vec<usize>,
    count: usize,
}

impl Mosaic {
    /// A cell from its row-major band list, which must be a square number long and name every
    /// band `0..n` at least once.
    pub fn new(bands: &[u32]) -> Result<Self> {
        let period = (bands.len() as f64).sqrt().round() as usize;
        if period == 0 || period * period != bands.len() {
            return Err(CoreError::invalid(
                "mosaic",
                format!("{} offsets is not a square cell", bands.len()),
            ));
        }
        let count = bands.iter().map(|&b| b as usize + 1).max().unwrap_or(0);
        if (0..count).any(|b| !bands.contains(&(b as u32))) {
            return Err(CoreError::invalid(
                "mosaic",
                format!("bands 0..{count} are not all present in {bands:?}"),
            ));
        }
        Ok(Mosaic {
            period,
            bands: bands.iter().map(|&b| b as usize).collect(),
            count,
        })
    }

    /// The 3 x 3 cell of the 9-band camera, band `k` at offset `(k / 3, k % 3)`.
    pub fn nine_band() -> Self {
        Mosaic {
            period: 3,
            bands: (0..9).collect(),
            count: 9,
        }
    }

    /// Cell side `p`.
    pub fn period(&self) -> usize {
        self.period
    }

    /// Number of bands.
    pub fn bands(&self) -> usize {
        self.count
    }

    /// The band of raw pixel `(x, y)`.
    #[inline]
    pub fn band_at(&self, x: usize, y: usize) -> usize {
        self.bands[(y % self.period) * self.period + x % self.period]
    }
}
