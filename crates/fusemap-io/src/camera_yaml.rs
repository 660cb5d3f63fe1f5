//! Camera intrinsics in OpenCV's FileStorage YAML (what `cv::FileStorage` and
//! `camera_calibration` write): `image_width`, `image_height`, `camera_matrix` and
//! `distortion_coefficients` as `!!opencv-matrix` blocks (or plain `rows/cols/data` maps).

use crate::atomic::{os_err, write_atomic};
use crate::{IoError, Result};
use fusemap_core::camera::CameraModel;
use std::io::Write;
use std::path::Path;

/// Writes intrinsics as OpenCV YAML (atomically).
pub fn write_camera_yaml(path: &Path, name: &str, c: &CameraModel) -> Result<()> {
    let [k1, k2, p1, p2, k3] = c.distortion;
    let text = format!(
        "%YAML:1.0\n---\ncamera_name: {name}\nimage_width: {}\nimage_height: {}\ncamera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ {:?}, 0., {:?}, 0., {:?}, {:?}, 0., 0., 1. ]\ndistortion_model: plumb_bob\ndistortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [ {k1:?}, {k2:?}, {p1:?}, {p2:?}, {k3:?} ]\n",
        c.width, c.height, c.fx, c.cx, c.fy, c.cy
    );
    write_atomic(path, |w| w.write_all(text.as_bytes()).map_err(os_err(path)))
}

/// The numbers of the `data: [...]` list that follows `key:` (possibly over several lines).
fn matrix(text: &str, key: &str, path: &Path) -> Result<Vec<f64>> {
    let start = text
        .find(&format!("{key}:"))
        .ok_or_else(|| IoError::format(path, format!("no '{key}'")))?;
    let rest = &text[start..];
    let open = rest
        .find("data:")
        .and_then(|d| rest[d..].find('[').map(|b| d + b + 1))
        .ok_or_else(|| IoError::format(path, format!("'{key}' has no data list")))?;
    let close = rest[open..]
        .find(']')
        .ok_or_else(|| IoError::format(path, format!("'{key}' data list is not closed")))?;
    rest[open..open + close]
        .split(',')
        .map(|v| v.trim())
        .filter(|v| !v.is_empty())
        .map(|v| {
            v.parse::<f64>()
                .map_err(|_| IoError::format(path, format!("'{key}': '{v}' is not a number")))
        })
        .collect()
}

fn integer(text: &str, key: &str, path: &Path) -> Result<u32> {
    text.lines()
        .find_map(|l| l.trim().strip_prefix(&format!("{key}:")))
        .ok_or_else(|| IoError::format(path, format!("no '{key}'")))?
        .trim()
        .parse()
        .map_err(|_| IoError::format(path, format!("'{key}' is not a whole number")))
}

/// Reads intrinsics from OpenCV YAML. Missing distortion terms are zero (4- and 5-term
/// lists are accepted, as are 8-term rational lists, whose extra terms are refused if non-zero).
pub fn read_camera_yaml(path: &Path) -> Result<CameraModel> {
    let text = crate::input_file::read_text(path)?;
    let k = matrix(&text, "camera_matrix", path)?;
    let [fx, _, cx, _, fy, cy, ..] = k[..] else {
        return Err(IoError::format(
            path,
            format!("camera_matrix has {} values, expected 9", k.len()),
        ));
    };
    let d = matrix(&text, "distortion_coefficients", path)?;
    if d.len() < 4 || d.iter().skip(5).any(|&v| v != 0.0) {
        return Err(IoError::format(
            path,
            format!("distortion_coefficients {d:?}: expected k1 k2 p1 p2 [k3] (Brown-Conrady)"),
        ));
    }
    let c = CameraModel {
        width: integer(&text, "image_width", path)?,
        height: integer(&text, "image_height", path)?,
        fx,
        fy,
        cx,
        cy,
        distortion: [d[0], d[1], d[2], d[3], d.get(4).copied().unwrap_or(0.0)],
    };
    if !(c.fx > 0.0 && c.fy > 0.0)
        || [c.cx, c.cy]
            .iter()
            .chain(&c.distortion)
            .any(|v| !v.is_finite())
    {
        return Err(IoError::format(
            path,
            "focal lengths must be positive and all values finite",
        ));
    }
    Ok(c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_opencv_style_input() {
        let c = CameraModel {
            width: 2048,
            height: 1536,
            fx: 1812.5,
            fy: 1809.25,
            cx: 1023.1,
            cy: 771.9,
            distortion: [-0.11, 0.07, 0.0012, -0.0007, -0.01],
        };
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("rgb.yaml");
        write_camera_yaml(&f, "rgb", &c).unwrap();
        assert_eq!(read_camera_yaml(&f).unwrap(), c);
        // As cv::FileStorage writes it: scientific notation, the list broken over lines.
        std::fs::write(
            &f,
            "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 5.0e+02, 0., 3.2e+02, 0.,\n       5.0e+02, 2.4e+02, 0., 0., 1. ]\ndistortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 4\n   dt: d\n   data: [ -0.1, 0.01, 0., 0. ]\n",
        )
        .unwrap();
        let c = read_camera_yaml(&f).unwrap();
        assert_eq!((c.fx, c.cy, c.distortion[4]), (500.0, 240.0, 0.0));
        std::fs::write(&f, "image_width: 640\n").unwrap();
        assert!(
            read_camera_yaml(&f)
                .unwrap_err()
                .to_string()
                .contains("camera_matrix")
        );
    }
}
