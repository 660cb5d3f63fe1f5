//! Colourising map points from an RGB image: each point the camera sees (by the z-buffer of
//! [`fusemap_core::visibility`]) takes its pixel's colour; hidden points and points outside
//! the image keep theirs.

use fusemap_core::camera::CameraModel;
use fusemap_core::image::{Image, PixelData};
use fusemap_core::visibility::{Seen, Visibility, visible_pixels};
use fusemap_core::{CoreError, MapPoints, Pose, Result};

/// Colours `points` (in the frame `t_camera_points` maps into the camera) from `image`, an
/// 8-bit RGB picture of `camera`. Returns how many points were coloured.
pub fn colourise(
    points: &mut MapPoints,
    t_camera_points: &Pose,
    camera: &CameraModel,
    image: &Image,
    visibility: Visibility,
) -> Result<usize> {
    let (w, h) = (camera.width as usize, camera.height as usize);
    let PixelData::U8(rgb) = image.data() else {
        return Err(CoreError::invalid("colourise", "the image is not 8-bit"));
    };
    if image.width() != w || image.height() != h || image.channels() != 3 {
        return Err(CoreError::invalid(
            "colourise",
            format!(
                "the image is {} x {} x {} but the camera {w} x {h} (RGB)",
                image.width(),
                image.height(),
                image.channels()
            ),
        ));
    }
    let seen = visible_pixels(points.positions(), t_camera_points, camera, visibility);
    let mut n = 0;
    for (c, s) in points.rgb_mut().iter_mut().zip(&seen) {
        if let Seen::At(x, y) = *s {
            let i = (y * w + x) * 3;
            *c = [rgb[i], rgb[i + 1], rgb[i + 2]];
            n += 1;
        }
    }
    Ok(n)
}
