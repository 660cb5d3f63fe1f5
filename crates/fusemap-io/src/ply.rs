//! PLY point clouds (Turk's Stanford format): binary little-endian writing with every column as
//! a vertex property; reading of ASCII and both binary encodings. Elements other than `vertex`
//! (faces, for instance) are skipped on reading.
//!
//! Normals are stored under the names most PLY tools expect (`nx ny nz`) and renamed to
//! fusemap's column names on reading. The frame id and stamp travel in `comment fusemap` lines.

use crate::atomic::{os_err, write_atomic};
use crate::bytes_reader::ByteReader;
use crate::cloud_view::CloudView;
use crate::scalar::{ColumnBuilder, Scalar};
use crate::{IoError, Result};
use fusemap_core::PointCloud;
use fusemap_core::labelled_map::columns::NORMAL;
use std::io::Write;
use std::path::Path;

const PLY_NORMAL: [&str; 3] = ["nx", "ny", "nz"];

fn ply_name(col: &str) -> &str {
    NORMAL
        .iter()
        .position(|n| *n == col)
        .map_or(col, |k| PLY_NORMAL[k])
}

fn column_name(prop: &str) -> &str {
    PLY_NORMAL
        .iter()
        .position(|n| *n == prop)
        .map_or(prop, |k| NORMAL[k])
}

fn scalar_name(s: Scalar) -> &'static str {
    match s {
        Scalar::I8 => "char",
        Scalar::U8 => "uchar",
        Scalar::I16 => "short",
        Scalar::U16 => "ushort",
        Scalar::I32 => "int",
        Scalar::U32 => "uint",
        Scalar::F32 => "float",
        Scalar::F64 => "double",
    }
}

fn parse_scalar(name: &str) -> Option<Scalar> {
    Some(match name {
        "char" | "int8" => Scalar::I8,
        "uchar" | "uint8" => Scalar::U8,
        "short" | "int16" => Scalar::I16,
        "ushort" | "uint16" => Scalar::U16,
        "int" | "int32" => Scalar::I32,
        "uint" | "uint32" => Scalar::U32,
        "float" | "float32" => Scalar::F32,
        "double" | "float64" => Scalar::F64,
        _ => return None,
    })
}

/// The PLY header of a view: `comment fusemap` lines, the vertex element, one property per column.
fn header(view: &CloudView<'_>, format: &str) -> String {
    let mut h = format!("ply\nformat {format} 1.0\ncomment written by fusemap\n");
    h += &format!("comment fusemap frame_id {}\n", view.frame_id);
    h += &format!("comment fusemap stamp_ns {}\n", view.stamp_ns);
    h += &format!("element vertex {}\n", view.positions.len());
    h += "property float x\nproperty float y\nproperty float z\n";
    for (name, col) in &view.columns {
        h += &format!(
            "property {} {}\n",
            scalar_name(col.scalar()),
            ply_name(name)
        );
    }
    h + "end_header\n"
}

/// Writes points as binary little-endian PLY (atomically).
pub fn write_ply(path: &Path, view: &CloudView<'_>) -> Result<()> {
    let stride = view.row_bytes();
    write_atomic(path, |w| {
        w.write_all(header(view, "binary_little_endian").as_bytes())
            .map_err(os_err(path))?;
        let mut buf = Vec::with_capacity(stride * 65_536);
        for i in 0..view.positions.len() {
            view.put_row_le(i, &mut buf);
            if buf.len() >= stride * 65_536 {
                w.write_all(&buf).map_err(os_err(path))?;
                buf.clear();
            }
        }
        w.write_all(&buf).map_err(os_err(path))
    })
}

/// Writes points as ASCII PLY (atomically), for fixtures and hand inspection.
pub fn write_ply_ascii(path: &Path, view: &CloudView<'_>) -> Result<()> {
    write_atomic(path, |w| {
        w.write_all(header(view, "ascii").as_bytes())
            .map_err(os_err(path))?;
        for i in 0..view.positions.len() {
            w.write_all(view.row_text(i).as_bytes())
                .map_err(os_err(path))?;
        }
        Ok(())
    })
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Encoding {
    Ascii,
    Binary { big_endian: bool },
}

#[derive(Debug)]
enum Property {
    Scalar(String, Scalar),
    List { count: Scalar, item: Scalar },
}

#[derive(Debug)]
struct Element {
    name: String,
    count: usize,
    properties: Vec<Property>,
}

struct Header {
    encoding: Encoding,
    elements: Vec<Element>,
    frame_id: String,
    stamp_ns: u64,
    /// Offset of the first byte after `end_header\n`.
    body: usize,
}

fn parse_header(data: &[u8], path: &Path) -> Result<Header> {
    if !data.starts_with(b"ply\n") && !data.starts_with(b"ply\r\n") {
        return Err(IoError::at(path, 0, "not a PLY file (no 'ply' magic line)"));
    }
    let end =
        find(data, b"end_header").ok_or_else(|| IoError::format(path, "no 'end_header' line"))?;
    let mut body = end + b"end_header".len();
    match data.get(body..body + 2) {
        Some([b'\r', b'\n']) => body += 2,
        Some([b'\n', _]) | Some([b'\n']) => body += 1,
        _ if data.len() == body + 1 && data[body] == b'\n' => body += 1,
        _ if data.len() == body => {}
        _ => {
            return Err(IoError::at(
                path,
                body as u64,
                "'end_header' is not followed by a newline",
            ));
        }
    }
    let text = std::str::from_utf8(&data[..end])
        .map_err(|e| IoError::at(path, e.valid_up_to() as u64, "header is not text"))?;
    if let Some((at, c)) = crate::text_lines::control_character(text) {
        return Err(IoError::at(
            path,
            at as u64,
            format!("header holds the control character {c:?}"),
        ));
    }
    let mut h = Header {
        encoding: Encoding::Ascii,
        elements: Vec::new(),
        frame_id: "map".into(),
        stamp_ns: 0,
        body,
    };
    let mut format_seen = false;
    let mut offset = 0usize;
    for line in text.lines() {
        let here = offset as u64;
        offset += line.len() + 1;
        let words: Vec<&str> = line.split_whitespace().collect();
        let bad = |what: &str| IoError::at(path, here, format!("{what}: '{}'", line.trim()));
        match words.as_slice() {
            ["ply"] | [] => {}
            ["format", f, _version] => {
                format_seen = true;
                h.encoding = match *f {
                    "ascii" => Encoding::Ascii,
                    "binary_little_endian" => Encoding::Binary { big_endian: false },
                    "binary_big_endian" => Encoding::Binary { big_endian: true },
                    _ => return Err(bad("unknown PLY format")),
                }
            }
            ["comment", "fusemap", "frame_id", id] => h.frame_id = (*id).to_owned(),
            ["comment", "fusemap", "stamp_ns", t] => {
                h.stamp_ns = t.parse().map_err(|_| bad("bad stamp"))?
            }
            ["comment", ..] | ["obj_info", ..] => {}
            ["element", name, count] => h.elements.push(Element {
                name: (*name).to_owned(),
                count: count.parse().map_err(|_| bad("bad element count"))?,
                properties: Vec::new(),
            }),
            ["property", "list", ct, it, _name] => {
                let prop = Property::List {
                    count: parse_scalar(ct).ok_or_else(|| bad("unknown property type"))?,
                    item: parse_scalar(it).ok_or_else(|| bad("unknown property type"))?,
                };
                h.elements
                    .last_mut()
                    .ok_or_else(|| bad("property before any element"))?
                    .properties
                    .push(prop);
            }
            ["property", ty, name] => {
                let s = parse_scalar(ty).ok_or_else(|| bad("unknown property type"))?;
                h.elements
                    .last_mut()
                    .ok_or_else(|| bad("property before any element"))?
                    .properties
                    .push(Property::Scalar(column_name(name).to_owned(), s));
            }
            _ => return Err(bad("unrecognised header line")),
        }
    }
    if !format_seen {
        return Err(IoError::format(path, "header has no 'format' line"));
    }
    Ok(h)
}

fn find(hay: &[u8], needle: &[u8]) -> Option<usize> {
    hay.windows(needle.len()).position(|w| w == needle)
}

/// Reads the `vertex` element of a PLY file into a cloud: `x y z` become positions (as f32),
/// every other scalar property a column of its type.
pub fn read_ply(path: &Path) -> Result<PointCloud> {
    let data = crate::input_file::read_bytes(path)?;
    parse_ply(&data, path)
}

/// [`read_ply`] on bytes already in memory; `path` names them in errors.
pub fn parse_ply(data: &[u8], path: &Path) -> Result<PointCloud> {
    let h = parse_header(data, path)?;
    let vi = h
        .elements
        .iter()
        .position(|e| e.name == "vertex")
        .ok_or_else(|| IoError::format(path, "no 'vertex' element"))?;
    let vertex = &h.elements[vi];
    let mut xyz = [None; 3];
    for (k, prop) in vertex.properties.iter().enumerate() {
        match prop {
            Property::Scalar(n, _) if n == "x" => xyz[0] = Some(k),
            Property::Scalar(n, _) if n == "y" => xyz[1] = Some(k),
            Property::Scalar(n, _) if n == "z" => xyz[2] = Some(k),
            Property::List { .. } => {
                return Err(IoError::format(
                    path,
                    "list properties on vertices are not supported",
                ));
            }
            _ => {}
        }
    }
    let [Some(ix), Some(iy), Some(iz)] = xyz else {
        return Err(IoError::format(path, "vertex element lacks x, y or z"));
    };
    let mut rows = match h.encoding {
        Encoding::Ascii => Rows::Ascii(AsciiRows::new(data, h.body, path)?),
        Encoding::Binary { big_endian } => Rows::Binary {
            r: ByteReader::at(data, h.body, path),
            big_endian,
        },
    };
    for e in &h.elements[..vi] {
        rows.skip_element(e)?;
    }
    let scalars: Vec<(usize, Scalar)> = vertex
        .properties
        .iter()
        .filter_map(|p| match p {
            Property::Scalar(_, s) => Some(*s),
            Property::List { .. } => None,
        })
        .enumerate()
        .collect();
    let stride: usize = scalars.iter().map(|(_, s)| s.size()).sum();
    rows.ensure(vertex.count, stride.max(1))?;
    let mut positions = Vec::with_capacity(vertex.count);
    // Where each scalar property goes: a coordinate of the position, or its own column.
    let slots: Vec<Option<usize>> = scalars
        .iter()
        .map(|&(k, _)| [ix, iy, iz].iter().position(|&c| c == k))
        .collect();
    let mut builders: Vec<Option<ColumnBuilder>> = scalars
        .iter()
        .zip(&slots)
        .map(|(&(_, s), slot)| slot.is_none().then(|| ColumnBuilder::new(s, vertex.count)))
        .collect();
    let mut pos = [0f32; 3];
    for _ in 0..vertex.count {
        rows.read_row(&scalars, |k, value| {
            match (value, slots[k], &mut builders[k]) {
                (Value::Bytes(b, be), Some(axis), _) => {
                    pos[axis] = scalars[k].1.decode_f64(b, be) as f32
                }
                (Value::Text(t), Some(axis), _) => pos[axis] = t.parse::<f64>().ok()? as f32,
                (Value::Bytes(b, be), None, Some(bld)) => bld.push_bytes(b, be),
                (Value::Text(t), None, Some(bld)) => bld.push_text(t)?,
                (_, None, None) => {}
            }
            Some(())
        })?;
        positions.push(pos);
    }
    for e in &h.elements[vi + 1..] {
        rows.skip_element(e)?;
    }
    rows.check_end(h.elements.iter().map(|e| e.count).sum())?;
    let mut cloud = PointCloud::new(positions, h.frame_id, h.stamp_ns);
    for (prop, bld) in vertex
        .properties
        .iter()
        .filter(|p| matches!(p, Property::Scalar(..)))
        .zip(builders)
    {
        if let (Property::Scalar(name, _), Some(b)) = (prop, bld) {
            cloud
                .add_column(name.clone(), b.finish())
                .map_err(|e| IoError::content(path, e))?;
        }
    }
    Ok(cloud)
}

enum Value<'a> {
    Bytes(&'a [u8], bool),
    Text(&'a str),
}

enum Rows<'a> {
    Ascii(AsciiRows<'a>),
    Binary { r: ByteReader<'a>, big_endian: bool },
}

impl<'a> Rows<'a> {
    fn ensure(&self, count: usize, stride: usize) -> Result<()> {
        match self {
            Rows::Binary { r, .. } => r.ensure(count, stride, "vertex element"),
            // Each ASCII row needs at least two bytes ("0\n").
            Rows::Ascii(a) => {
                if count > a.remaining() / 2 + 1 {
                    Err(IoError::at(
                        a.path,
                        a.pos as u64,
                        format!("{count} vertices declared, the file is too short to hold them"),
                    ))
                } else {
                    Ok(())
                }
            }
        }
    }

    /// Fails when data goes on after the `rows` the header's elements declare: the counts
    /// would be lying about the file.
    fn check_end(&mut self, rows: usize) -> Result<()> {
        match self {
            Rows::Binary { r, .. } if r.remaining() > 0 => Err(IoError::at(
                r_path(r),
                r.pos() as u64,
                format!(
                    "{} bytes go on after the {rows} rows the header declares",
                    r.remaining()
                ),
            )),
            Rows::Ascii(a) => match a.next_line() {
                Ok((at, line)) => Err(IoError::at(
                    a.path,
                    at as u64,
                    format!(
                        "rows go on after the {rows} the header declares: '{}'",
                        line.chars().take(40).collect::<String>()
                    ),
                )),
                Err(_) => Ok(()),
            },
            Rows::Binary { .. } => Ok(()),
        }
    }

    /// Reads one row of scalar properties, calling `f(index, value)` for each.
    fn read_row(
        &mut self,
        scalars: &[(usize, Scalar)],
        mut f: impl FnMut(usize, Value<'_>) -> Option<()>,
    ) -> Result<()> {
        match self {
            Rows::Binary { r, big_endian } => {
                for &(k, s) in scalars {
                    let at = r.pos();
                    let b = r.take(s.size())?;
                    f(k, Value::Bytes(b, *big_endian))
                        .ok_or_else(|| IoError::at(r_path(r), at as u64, "bad value"))?;
                }
                Ok(())
            }
            Rows::Ascii(a) => {
                let (line_at, line) = a.next_line()?;
                let mut tokens = line.split_whitespace();
                for &(k, s) in scalars {
                    let t = tokens.next().ok_or_else(|| {
                        IoError::at(a.path, line_at as u64, "row has too few values")
                    })?;
                    f(k, Value::Text(t)).ok_or_else(|| {
                        IoError::at(
                            a.path,
                            line_at as u64,
                            format!("'{t}' is not a valid {}", scalar_name(s)),
                        )
                    })?;
                }
                Ok(())
            }
        }
    }

    fn skip_element(&mut self, e: &Element) -> Result<()> {
        for _ in 0..e.count {
            match self {
                Rows::Ascii(a) => {
                    a.next_line()?;
                }
                Rows::Binary { r, big_endian } => {
                    for p in &e.properties {
                        match p {
                            Property::Scalar(_, s) => {
                                r.take(s.size())?;
                            }
                            Property::List { count, item } => {
                                let n = count.decode_f64(r.take(count.size())?, *big_endian);
                                if n.is_nan() || n < 0.0 {
                                    return Err(IoError::at(
                                        r_path(r),
                                        r.pos() as u64,
                                        "negative list length",
                                    ));
                                }
                                r.take(n as usize * item.size())?;
                            }
                        }
                    }
                }
            }
        }
        Ok(())
    }
}

fn r_path<'a>(r: &ByteReader<'a>) -> &'a Path {
    r.file()
}

struct AsciiRows<'a> {
    text: &'a str,
    /// Offset within `text`; `base + pos` is the offset in the file.
    pos: usize,
    base: usize,
    path: &'a Path,
}

impl<'a> AsciiRows<'a> {
    fn new(data: &'a [u8], body: usize, path: &'a Path) -> Result<Self> {
        let text = std::str::from_utf8(&data[body..]).map_err(|e| {
            IoError::at(
                path,
                (body + e.valid_up_to()) as u64,
                "ASCII body is not text",
            )
        })?;
        Ok(AsciiRows {
            text,
            pos: 0,
            base: body,
            path,
        })
    }

    fn remaining(&self) -> usize {
        self.text.len() - self.pos
    }

    fn next_line(&mut self) -> Result<(usize, &'a str)> {
        loop {
            if self.pos >= self.text.len() {
                return Err(IoError::at(
                    self.path,
                    (self.base + self.pos) as u64,
                    "file ends before all rows were read",
                ));
            }
            let rest = &self.text[self.pos..];
            let len = rest.find('\n').unwrap_or(rest.len());
            let at = self.base + self.pos;
            self.pos += (len + 1).min(rest.len());
            let line = &rest[..len];
            if !line.trim().is_empty() {
                return Ok((at, line));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fusemap_core::AttributeColumn;

    fn cloud() -> PointCloud {
        PointCloud::new(vec![[1.0, 2.0, 3.0], [-4.5, 0.25, 1e-3]], "lidar", 42)
            .with_column("intensity", AttributeColumn::F32(vec![0.5, f32::NAN]))
            .unwrap()
            .with_column("material", AttributeColumn::U16(vec![3, 65535]))
            .unwrap()
            .with_column("normal_x", AttributeColumn::F32(vec![1.0, 0.0]))
            .unwrap()
    }

    fn same(a: &PointCloud, b: &PointCloud) {
        assert_eq!(a.positions(), b.positions());
        assert_eq!(a.frame_id, b.frame_id);
        for (name, col) in a.columns() {
            let other = b.column(name).unwrap_or_else(|| panic!("missing {name}"));
            assert_eq!(col.type_name(), other.type_name());
            for i in 0..a.len() {
                let (x, y) = (col.get_f64(i).unwrap(), other.get_f64(i).unwrap());
                assert!(
                    x == y || (x.is_nan() && y.is_nan()),
                    "{name}[{i}]: {x} vs {y}"
                );
            }
        }
    }

    #[test]
    fn binary_and_ascii_round_trips() {
        let dir = tempfile::tempdir().unwrap();
        let bin = dir.path().join("c.ply");
        write_ply(&bin, &CloudView::from(&cloud())).unwrap();
        let text = std::fs::read(&bin).unwrap();
        assert!(find(&text, b"property float nx").is_some());
        let back = read_ply(&bin).unwrap();
        same(&cloud(), &back);
        assert_eq!(back.stamp_ns, 42);
        let asc = dir.path().join("a.ply");
        write_ply_ascii(&asc, &CloudView::from(&cloud())).unwrap();
        same(&cloud(), &read_ply(&asc).unwrap());
    }

    #[test]
    fn big_endian_with_faces_before_vertices() {
        let mut data = b"ply\nformat binary_big_endian 1.0\nelement face 1\nproperty list uchar int vertex_indices\nelement vertex 1\nproperty double x\nproperty double y\nproperty double z\nproperty short t\nend_header\n".to_vec();
        data.push(3);
        for i in [0i32, 1, 2] {
            data.extend_from_slice(&i.to_be_bytes());
        }
        for v in [1.5f64, -2.0, 3.0] {
            data.extend_from_slice(&v.to_be_bytes());
        }
        data.extend_from_slice(&(-7i16).to_be_bytes());
        let c = parse_ply(&data, Path::new("be.ply")).unwrap();
        assert_eq!(c.positions(), &[[1.5, -2.0, 3.0]]);
        assert_eq!(c.column("t"), Some(&AttributeColumn::I32(vec![-7])));
    }

    #[test]
    fn malformed_files_are_errors_with_offsets() {
        let p = Path::new("bad.ply");
        let header = "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
        let e = parse_ply(header.as_bytes(), p).unwrap_err().to_string();
        assert!(e.contains("bad.ply") && e.contains("1000000000"), "{e}");
        let e = parse_ply(b"PLY\n", p).unwrap_err().to_string();
        assert!(e.contains("magic"), "{e}");
        let e = parse_ply(
            b"ply\nformat ascii 1.0\nelement vertex 1\nproperty quaternion x\nend_header\n",
            p,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("unknown property type"), "{e}");
        // A NUL inside a property name (found by the PLY fuzz target: the renamed column was
        // dropped and the file read as other data) is damage, at its byte offset.
        let e = parse_ply(
            b"ply\nformat ascii 1.0\nelement vertex 0\nproperty float \0x\nend_header\n",
            p,
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("control character") && e.contains("byte 53"),
            "{e}"
        );
        let e = parse_ply(b"ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nend_header\n1 2 3\n1 2\n", p)
            .unwrap_err()
            .to_string();
        assert!(e.contains("too few values"), "{e}");
        let mut truncated = cloud_bytes();
        truncated.truncate(truncated.len() - 3);
        let e = parse_ply(&truncated, p).unwrap_err().to_string();
        assert!(e.contains("bytes"), "{e}");
    }

    /// More data than the header declares is an error naming both: 50 ASCII rows under
    /// `element vertex 10`, and bytes after a binary body.
    #[test]
    fn data_beyond_the_declared_rows_is_an_error() {
        let p = Path::new("lie.ply");
        let rows: String = (0..50).map(|i| format!("{i} 0 1\n")).collect();
        let head = |n: usize| {
            format!(
                "ply\nformat ascii 1.0\nelement vertex {n}\nproperty float x\nproperty float y\nproperty float z\nend_header\n"
            )
        };
        let e = parse_ply(format!("{}{rows}", head(10)).as_bytes(), p)
            .unwrap_err()
            .to_string();
        assert!(e.contains("lie.ply") && e.contains("after the 10"), "{e}");
        assert_eq!(
            parse_ply(format!("{}{rows}", head(50)).as_bytes(), p)
                .unwrap()
                .len(),
            50
        );
        let mut long = cloud_bytes();
        long.extend_from_slice(&[0; 12]);
        let e = parse_ply(&long, p).unwrap_err().to_string();
        assert!(e.contains("12 bytes go on"), "{e}");
    }

    fn cloud_bytes() -> Vec<u8> {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("c.ply");
        write_ply(&f, &CloudView::from(&cloud())).unwrap();
        std::fs::read(f).unwrap()
    }
}
