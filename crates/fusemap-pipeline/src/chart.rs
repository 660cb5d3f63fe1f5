//! Plain PNG charts for the calibration reports: a white canvas with a frame and a light grid
//! of tenths, data in its own ranges drawn with imageproc's lines, dots and bars. The charts
//! carry no text; the job's metrics.json gives each chart's ranges.

use crate::Result;
use fusemap_core::image::{Image, PixelData};
use image::{Rgb, RgbImage};
use imageproc::drawing::{
    draw_filled_circle_mut, draw_filled_rect_mut, draw_hollow_rect_mut, draw_line_segment_mut,
};
use imageproc::rect::Rect;
use serde::Serialize;
use std::path::Path;

/// A chart's data ranges, as metrics.json reports them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Ranges {
    pub x: [f64; 2],
    pub y: [f64; 2],
}

/// A canvas mapping data ranges onto pixels.
pub struct Chart {
    img: RgbImage,
    ranges: Ranges,
    margin: f32,
}

const GRID: Rgb<u8> = Rgb([225, 225, 225]);

impl Chart {
    /// A `w x h` chart over `ranges` (an empty range is widened, a non-finite one replaced
    /// by `[0, 1]`).
    pub fn new(w: u32, h: u32, mut ranges: Ranges) -> Self {
        for r in [&mut ranges.x, &mut ranges.y] {
            if r.iter().any(|v| !v.is_finite()) {
                *r = [0.0, 1.0];
            } else if r[1] <= r[0] {
                r[1] = r[0] + 1.0;
            }
        }
        let mut img = RgbImage::from_pixel(w, h, Rgb([255, 255, 255]));
        let margin = 20.0;
        for k in 1..10 {
            let f = k as f32 / 10.0;
            let x = margin + f * (w as f32 - 2.0 * margin);
            let y = margin + f * (h as f32 - 2.0 * margin);
            draw_line_segment_mut(&mut img, (x, margin), (x, h as f32 - margin), GRID);
            draw_line_segment_mut(&mut img, (margin, y), (w as f32 - margin, y), GRID);
        }
        let frame = Rect::at(margin as i32, margin as i32)
            .of_size(w - 2 * margin as u32, h - 2 * margin as u32);
        draw_hollow_rect_mut(&mut img, frame, Rgb([0, 0, 0]));
        Chart {
            img,
            ranges,
            margin,
        }
    }

    /// The ranges drawn.
    pub fn ranges(&self) -> Ranges {
        self.ranges
    }

    fn pixel(&self, x: f64, y: f64) -> (f32, f32) {
        let (w, h) = (self.img.width() as f32, self.img.height() as f32);
        let fx = ((x - self.ranges.x[0]) / (self.ranges.x[1] - self.ranges.x[0])) as f32;
        let fy = ((y - self.ranges.y[0]) / (self.ranges.y[1] - self.ranges.y[0])) as f32;
        (
            self.margin + fx * (w - 2.0 * self.margin),
            h - self.margin - fy * (h - 2.0 * self.margin),
        )
    }

    /// A polyline through `points`.
    pub fn line(&mut self, points: &[(f64, f64)], colour: [u8; 3]) {
        for w in points.windows(2) {
            let (a, b) = (self.pixel(w[0].0, w[0].1), self.pixel(w[1].0, w[1].1));
            draw_line_segment_mut(&mut self.img, a, b, Rgb(colour));
        }
    }

    /// A dot of `radius` pixels at each point.
    pub fn dots(&mut self, points: &[(f64, f64)], radius: i32, colour: [u8; 3]) {
        for &(x, y) in points {
            let (u, v) = self.pixel(x, y);
            draw_filled_circle_mut(&mut self.img, (u as i32, v as i32), radius, Rgb(colour));
        }
    }

    /// A bar from `x0` to `x1`, from the bottom of the range up to `y`.
    pub fn bar(&mut self, x0: f64, x1: f64, y: f64, colour: [u8; 3]) {
        let (a, top) = self.pixel(x0, y);
        let (b, bottom) = self.pixel(x1, self.ranges.y[0]);
        let (w, h) = ((b - a).max(1.0) as u32, (bottom - top).max(1.0) as u32);
        draw_filled_rect_mut(
            &mut self.img,
            Rect::at(a as i32, top as i32).of_size(w, h),
            Rgb(colour),
        );
    }

    /// Writes the chart as PNG (atomically).
    pub fn write(self, path: &Path) -> Result<()> {
        let (w, h) = (self.img.width() as usize, self.img.height() as usize);
        let img = Image::new(w, h, 3, PixelData::U8(self.img.into_raw()))?;
        Ok(fusemap_io::png::write_png(path, &img)?)
    }
}
