//! Point-set CSV files as seed 000's calibration sets come: `#` comment lines, a header
//! `id,x_m,y_m[,z_m]`, then one point a row (metres). The calibration jobs pair radar
//! estimates with true positions by `id`. [`read_id_table`] reads any such table of an id and
//! numbers (the board poses of `calibrate radar-board`).

use crate::{IoError, Result};
use fusemap_core::csv_fields::csv_fields;
use std::borrow::Cow;
use std::path::Path;

/// Points by id, all of one dimension (2 or 3).
#[derive(Debug, Clone, PartialEq)]
pub struct PointSet {
    pub dims: usize,
    pub points: Vec<(String, Vec<f64>)>,
}

/// Reads a point-set CSV. Fails, naming the file and the line, on a missing or unknown
/// header, a row of the wrong width, a number that does not parse or is not finite, or a
/// repeated id.
pub fn read_points_csv(path: &Path) -> Result<PointSet> {
    let (found, points) =
        read_id_table(path, &[&["id", "x_m", "y_m"], &["id", "x_m", "y_m", "z_m"]])?;
    Ok(PointSet {
        dims: 2 + found,
        points,
    })
}

/// Rows of a table: each row's id and values.
pub type IdRows = Vec<(String, Vec<f64>)>;

/// Reads a CSV of an id and numbers a row whose header is one of `headers` (`#` comment lines
/// and blank lines skipped): the index of the header found and each row's id and values.
/// Fails, naming the file and the line, on a missing or unknown header, a row of the wrong
/// width, a number that does not parse or is not finite, or a repeated id.
pub fn read_id_table(path: &Path, headers: &[&[&str]]) -> Result<(usize, IdRows)> {
    let text = crate::input_file::read_text(path)?;
    let bad = |line: usize, what: String| IoError::format(path, format!("line {line}: {what}"));
    let named: Vec<String> = headers.iter().map(|h| h.join(",")).collect();
    let mut rows = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
    let (hl, header) = rows
        .next()
        .ok_or_else(|| IoError::format(path, format!("no header ({})", named.join(" or "))))?;
    let cols: Vec<Cow<str>> = csv_fields(header);
    let found = headers
        .iter()
        .position(|h| *h == cols.as_slice())
        .ok_or_else(|| {
            bad(
                hl,
                format!("header '{header}' is not {}", named.join(" or ")),
            )
        })?;
    let width = headers[found].len();
    let mut points: IdRows = Vec::new();
    for (n, line) in rows {
        let f = csv_fields(line);
        if f.len() != width {
            return Err(bad(n, format!("{} fields, {width} expected", f.len())));
        }
        let v = f[1..]
            .iter()
            .map(|s| s.parse::<f64>().ok().filter(|v| v.is_finite()))
            .collect::<Option<Vec<f64>>>()
            .ok_or_else(|| {
                bad(
                    n,
                    format!("'{line}' holds a value that is not a finite number"),
                )
            })?;
        if points.iter().any(|(id, _)| *id == f[0]) {
            return Err(bad(n, format!("id {} appears twice", f[0])));
        }
        points.push((f[0].to_string(), v));
    }
    Ok((found, points))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file(text: &str) -> (tempfile::TempDir, std::path::PathBuf) {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("p.csv");
        std::fs::write(&p, text).unwrap();
        (dir, p)
    }

    #[test]
    fn reads_2d_and_3d_sets() {
        let (_d, p) = file("# radar\nid,x_m,y_m\n0,0.25,0.12\n1,0.3,-0.1\n");
        let s = read_points_csv(&p).unwrap();
        assert_eq!(s.dims, 2);
        assert_eq!(s.points[1], ("1".into(), vec![0.3, -0.1]));
        let (_d, p) = file("id,x_m,y_m,z_m\na,1,2,3\n");
        assert_eq!(read_points_csv(&p).unwrap().dims, 3);
    }

    /// A header and ids in quotes, as pandas and spreadsheets write them, read as plain ones.
    #[test]
    fn quoted_fields_are_read() {
        let (_d, p) = file("\"id\",\"x_m\",\"y_m\"\n\"post, left\",0.25,0.12\n");
        let s = read_points_csv(&p).unwrap();
        assert_eq!(s.points[0], ("post, left".into(), vec![0.25, 0.12]));
    }

    #[test]
    fn bad_files_name_the_line() {
        for (text, what) in [
            ("id,x,y\n0,1,2\n", "header"),
            ("id,x_m,y_m\n0,1\n", "line 2"),
            ("id,x_m,y_m\n0,1,nan\n", "finite"),
            ("id,x_m,y_m\n0,1,2\n0,3,4\n", "twice"),
            ("# only a comment\n", "no header"),
        ] {
            let (_d, p) = file(text);
            let e = read_points_csv(&p).unwrap_err().to_string();
            assert!(e.contains(what) && e.contains("p.csv"), "{e}");
        }
    }
}
