//! LabelMe annotation files: polygons with a label each, over one image.

use crate::atomic::{os_err, write_atomic};
use crate::{IoError, Result};
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::Path;

/// One labelled shape (`shape_type` is `polygon` or `rectangle`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Shape {
    pub label: String,
    /// Pixel coordinates `[x, y]`, x right, y down, origin at the top-left corner.
    pub points: Vec<[f64; 2]>,
    #[serde(default)]
    pub group_id: Option<i64>,
    #[serde(default = "polygon")]
    pub shape_type: String,
    #[serde(default)]
    pub flags: serde_json::Map<String, serde_json::Value>,
}

fn polygon() -> String {
    "polygon".into()
}

/// A LabelMe file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Annotation {
    #[serde(default)]
    pub version: String,
    #[serde(default)]
    pub flags: serde_json::Map<String, serde_json::Value>,
    pub shapes: Vec<Shape>,
    pub image_path: String,
    #[serde(default)]
    pub image_data: Option<String>,
    pub image_height: u32,
    pub image_width: u32,
}

/// Writes a LabelMe JSON file (atomically).
pub fn write_labelme(path: &Path, a: &Annotation) -> Result<()> {
    let text = serde_json::to_string_pretty(a)
        .map_err(|e| IoError::format(path, format!("LabelMe JSON: {e}")))?;
    write_atomic(path, |w| w.write_all(text.as_bytes()).map_err(os_err(path)))
}

/// Reads a LabelMe JSON file; shapes need at least three points (two for a rectangle).
pub fn read_labelme(path: &Path) -> Result<Annotation> {
    let text = crate::input_file::read_text(path)?;
    let a: Annotation = serde_json::from_str(&text)
        .map_err(|e| IoError::format(path, format!("LabelMe JSON: {e}")))?;
    for (i, s) in a.shapes.iter().enumerate() {
        let need = if s.shape_type == "rectangle" { 2 } else { 3 };
        if s.points.len() < need || s.points.iter().flatten().any(|v| !v.is_finite()) {
            return Err(IoError::format(
                path,
                format!(
                    "shape {i} ('{}'): {} points, at least {need} finite ones needed",
                    s.label,
                    s.points.len()
                ),
            ));
        }
    }
    Ok(a)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_labelme_output_reads() {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("a.json");
        let a = Annotation {
            version: "5.2.1".into(),
            flags: Default::default(),
            shapes: vec![Shape {
                label: "wood".into(),
                points: vec![[1.0, 2.0], [30.0, 2.0], [30.0, 40.5]],
                group_id: None,
                shape_type: "polygon".into(),
                flags: Default::default(),
            }],
            image_path: "ms.png".into(),
            image_data: None,
            image_height: 48,
            image_width: 60,
        };
        write_labelme(&f, &a).unwrap();
        assert_eq!(read_labelme(&f).unwrap(), a);
        std::fs::write(&f, r#"{"shapes":[{"label":"x","points":[[0,0]]}],"imagePath":"i.png","imageHeight":1,"imageWidth":1}"#).unwrap();
        assert!(
            read_labelme(&f)
                .unwrap_err()
                .to_string()
                .contains("shape 0")
        );
    }
}
