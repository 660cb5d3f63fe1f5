//! Images from the RGB and multispectral cameras.

use crate::{CoreError, Result};

/// Pixel storage of an [`Image`], row-major, channels interleaved.
#[derive(Debug, Clone, PartialEq)]
pub enum PixelData {
    U8(Vec<u8>),
    U16(Vec<u16>),
    F32(Vec<f32>),
}

impl PixelData {
    fn len(&self) -> usize {
        match self {
            PixelData::U8(v) => v.len(),
            PixelData::U16(v) => v.len(),
            PixelData::F32(v) => v.len(),
        }
    }
}

/// A width x height x channels image.
#[derive(Debug, Clone, PartialEq)]
pub struct Image {
    width: usize,
    height: usize,
    channels: usize,
    data: PixelData,
}

impl Image {
    /// An image whose data length must be `width * height * channels`.
    pub fn new(width: usize, height: usize, channels: usize, data: PixelData) -> Result<Self> {
        let expected = width
            .checked_mul(height)
            .and_then(|v| v.checked_mul(channels))
            .ok_or_else(|| CoreError::invalid("image", "dimensions overflow"))?;
        if data.len() != expected || channels == 0 {
            return Err(CoreError::length("image data", data.len(), expected));
        }
        Ok(Image {
            width,
            height,
            channels,
            data,
        })
    }

    pub fn width(&self) -> usize {
        self.width
    }

    pub fn height(&self) -> usize {
        self.height
    }

    pub fn channels(&self) -> usize {
        self.channels
    }

    /// The pixel data.
    pub fn data(&self) -> &PixelData {
        &self.data
    }

    /// The mean over channels of every pixel as 8-bit grey, row by row (16-bit samples keep
    /// their high byte, f32 samples are taken as `[0, 1]`).
    pub fn grey8(&self) -> Vec<u8> {
        let c = self.channels.max(1);
        match &self.data {
            PixelData::U8(v) => v
                .chunks_exact(c)
                .map(|p| (p.iter().map(|&x| u32::from(x)).sum::<u32>() / c as u32) as u8)
                .collect(),
            PixelData::U16(v) => v
                .chunks_exact(c)
                .map(|p| ((p.iter().map(|&x| u32::from(x)).sum::<u32>() / c as u32) >> 8) as u8)
                .collect(),
            PixelData::F32(v) => v
                .chunks_exact(c)
                .map(|p| (p.iter().sum::<f32>() / c as f32 * 255.0).clamp(0.0, 255.0) as u8)
                .collect(),
        }
    }

    /// Channel `c` of pixel `(x, y)` as f32 (`None` outside the image).
    pub fn get(&self, x: usize, y: usize, c: usize) -> Option<f32> {
        if x >= self.width || y >= self.height || c >= self.channels {
            return None;
        }
        let i = (y * self.width + x) * self.channels + c;
        Some(match &self.data {
            PixelData::U8(v) => f32::from(v[i]),
            PixelData::U16(v) => f32::from(v[i]),
            PixelData::F32(v) => v[i],
        })
    }
}

/// A reflectance cube `H x W x B` (f32 in `[0, 1]` nominally), bands interleaved per pixel,
/// with the centre wavelength of each band.
#[derive(Debug, Clone, PartialEq)]
pub struct SpectralImage {
    width: usize,
    height: usize,
    band_centres_nm: Vec<f64>,
    data: Vec<f32>,
}

impl SpectralImage {
    /// A cube whose data length must be `width * height * bands`.
    pub fn new(
        width: usize,
        height: usize,
        band_centres_nm: Vec<f64>,
        data: Vec<f32>,
    ) -> Result<Self> {
        let expected = width
            .checked_mul(height)
            .and_then(|v| v.checked_mul(band_centres_nm.len()))
            .ok_or_else(|| CoreError::invalid("spectral image", "dimensions overflow"))?;
        if data.len() != expected || band_centres_nm.is_empty() {
            return Err(CoreError::length(
                "spectral image data",
                data.len(),
                expected,
            ));
        }
        Ok(SpectralImage {
            width,
            height,
            band_centres_nm,
            data,
        })
    }

    pub fn width(&self) -> usize {
        self.width
    }

    pub fn height(&self) -> usize {
        self.height
    }

    /// Band centre wavelengths, nm.
    pub fn band_centres_nm(&self) -> &[f64] {
        &self.band_centres_nm
    }

    /// The spectrum of pixel `(x, y)`.
    pub fn spectrum(&self, x: usize, y: usize) -> Option<&[f32]> {
        if x >= self.width || y >= self.height {
            return None;
        }
        let b = self.band_centres_nm.len();
        let i = (y * self.width + x) * b;
        self.data.get(i..i + b)
    }
}
