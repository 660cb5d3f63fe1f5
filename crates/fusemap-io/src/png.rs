//! PNG images: 8-bit grey or RGB (camera frames, label masks) and 16-bit grey (raw
//! multispectral mosaics and their dark and white references).

use crate::atomic::write_atomic;
use crate::{IoError, Result};
use fusemap_core::image::{Image, PixelData};
use image::{DynamicImage, ImageFormat};
use std::path::Path;

/// Writes an 8-bit (1 or 3 channels) or 16-bit (1 channel) image as PNG (atomically).
pub fn write_png(path: &Path, img: &Image) -> Result<()> {
    let (w, h) = (img.width() as u32, img.height() as u32);
    let bad = || {
        IoError::format(
            path,
            format!(
                "{} x {} x {} image does not fit a PNG",
                w,
                h,
                img.channels()
            ),
        )
    };
    let dynamic = match (img.data(), img.channels()) {
        (PixelData::U8(v), 1) => {
            DynamicImage::ImageLuma8(image::GrayImage::from_raw(w, h, v.clone()).ok_or_else(bad)?)
        }
        (PixelData::U8(v), 3) => {
            DynamicImage::ImageRgb8(image::RgbImage::from_raw(w, h, v.clone()).ok_or_else(bad)?)
        }
        (PixelData::U16(v), 1) => DynamicImage::ImageLuma16(
            image::ImageBuffer::<image::Luma<u16>, Vec<u16>>::from_raw(w, h, v.clone())
                .ok_or_else(bad)?,
        ),
        _ => {
            return Err(IoError::format(
                path,
                "PNG output takes u8 grey or RGB, or u16 grey images",
            ));
        }
    };
    write_atomic(path, |out| {
        dynamic
            .write_to(out, ImageFormat::Png)
            .map_err(|e| IoError::format(path, format!("encoding PNG: {e}")))
    })
}

/// Reads a PNG as u8 grey/RGB or u16 grey (RGBA and grey-alpha lose their alpha; 16-bit colour
/// is reduced to 8 bits per channel).
pub fn read_png(path: &Path) -> Result<Image> {
    let data = crate::input_file::read_bytes(path)?;
    let img = image::load_from_memory_with_format(&data, ImageFormat::Png)
        .map_err(|e| IoError::format(path, format!("decoding PNG: {e}")))?;
    let (w, h) = (img.width() as usize, img.height() as usize);
    let made = match img {
        DynamicImage::ImageLuma8(b) => Image::new(w, h, 1, PixelData::U8(b.into_raw())),
        DynamicImage::ImageLuma16(b) => Image::new(w, h, 1, PixelData::U16(b.into_raw())),
        DynamicImage::ImageLumaA8(_) => {
            Image::new(w, h, 1, PixelData::U8(img.to_luma8().into_raw()))
        }
        other => Image::new(w, h, 3, PixelData::U8(other.to_rgb8().into_raw())),
    };
    made.map_err(|e| IoError::content(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn u8_rgb_and_u16_grey_round_trip() {
        let dir = tempfile::tempdir().unwrap();
        let rgb = Image::new(3, 2, 3, PixelData::U8((0..18).collect())).unwrap();
        let f = dir.path().join("rgb.png");
        write_png(&f, &rgb).unwrap();
        assert_eq!(read_png(&f).unwrap(), rgb);
        let raw = Image::new(3, 3, 1, PixelData::U16((0..9).map(|v| v * 7000).collect())).unwrap();
        let f = dir.path().join("raw.png");
        write_png(&f, &raw).unwrap();
        assert_eq!(read_png(&f).unwrap(), raw);
        std::fs::write(&f, b"\x89PNG\r\n\x1a\nnot really").unwrap();
        assert!(read_png(&f).unwrap_err().to_string().contains("raw.png"));
        let float = Image::new(1, 1, 1, PixelData::F32(vec![0.5])).unwrap();
        assert!(write_png(&f, &float).is_err());
    }
}
