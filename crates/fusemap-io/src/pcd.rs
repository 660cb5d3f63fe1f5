//! PCD point clouds (the Point Cloud Library's format, v0.7).
//!
//! Writes `ascii` or `binary`; reads `ascii`, `binary` and `binary_compressed` (LZF). Colour
//! follows PCL: `red green blue` u8 columns are packed into one `rgb` field
//! (`0x00RRGGBB` in the bits of an f32) on writing and unpacked on reading. Fields with
//! `COUNT > 1` become columns `name_0`, `name_1`, ... The frame id and stamp travel in
//! `# fusemap` comment lines.

use crate::atomic::{os_err, write_atomic};
use crate::bytes_reader::ByteReader;
use crate::cloud_view::{CloudView, ColumnRef};
use crate::scalar::{ColumnBuilder, Scalar};
use crate::{IoError, Result};
use fusemap_core::labelled_map::columns::{BLUE, GREEN, RED};
use fusemap_core::{AttributeColumn, PointCloud};
use std::io::Write;
use std::path::Path;

/// Body encoding of a written PCD file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PcdEncoding {
    Ascii,
    Binary,
}

fn type_code(s: Scalar) -> (char, usize) {
    let code = match s {
        Scalar::I8 | Scalar::I16 | Scalar::I32 => 'I',
        Scalar::U8 | Scalar::U16 | Scalar::U32 => 'U',
        Scalar::F32 | Scalar::F64 => 'F',
    };
    (code, s.size())
}

fn parse_type(code: &str, size: &str) -> Option<Scalar> {
    Some(match (code, size) {
        ("I", "1") => Scalar::I8,
        ("U", "1") => Scalar::U8,
        ("I", "2") => Scalar::I16,
        ("U", "2") => Scalar::U16,
        ("I", "4") => Scalar::I32,
        ("U", "4") => Scalar::U32,
        ("F", "4") => Scalar::F32,
        ("F", "8") => Scalar::F64,
        _ => return None,
    })
}

/// Writes points as PCD v0.7 (atomically). `red green blue` u8 columns are written as one
/// packed `rgb` field, as PCL expects.
pub fn write_pcd(path: &Path, view: &CloudView<'_>, encoding: PcdEncoding) -> Result<()> {
    let rgb =
        [RED, GREEN, BLUE].map(|c| view.column(c).copied().filter(|c| c.scalar() == Scalar::U8));
    let packed;
    let mut view = view.clone();
    if let [Some(r), Some(g), Some(b)] = rgb {
        packed = [r, g, b];
        let at = view
            .columns
            .iter()
            .position(|(n, _)| *n == RED)
            .unwrap_or(0);
        view.columns
            .retain(|(n, _)| ![RED, GREEN, BLUE].contains(n));
        view.columns.insert(
            at.min(view.columns.len()),
            ("rgb", ColumnRef::PackedRgb(&packed)),
        );
    }
    let mut fields = vec!["x", "y", "z"];
    let mut sizes = vec!["4".to_owned(); 3];
    let mut types = vec!["F".to_owned(); 3];
    for (name, col) in &view.columns {
        let (code, size) = type_code(col.scalar());
        fields.push(name);
        sizes.push(size.to_string());
        types.push(code.to_string());
    }
    let n = view.positions.len();
    let header = format!(
        "# .PCD v0.7 - Point Cloud Data file format\n# fusemap frame_id {}\n# fusemap stamp_ns {}\nVERSION 0.7\nFIELDS {}\nSIZE {}\nTYPE {}\nCOUNT {}\nWIDTH {n}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {n}\nDATA {}\n",
        view.frame_id,
        view.stamp_ns,
        fields.join(" "),
        sizes.join(" "),
        types.join(" "),
        vec!["1"; fields.len()].join(" "),
        match encoding {
            PcdEncoding::Ascii => "ascii",
            PcdEncoding::Binary => "binary",
        }
    );
    write_atomic(path, |w| {
        w.write_all(header.as_bytes()).map_err(os_err(path))?;
        let mut buf = Vec::with_capacity(1 << 20);
        for i in 0..n {
            match encoding {
                PcdEncoding::Binary => view.put_row_le(i, &mut buf),
                PcdEncoding::Ascii => buf.extend_from_slice(view.row_text(i).as_bytes()),
            }
            if buf.len() >= 1 << 20 {
                w.write_all(&buf).map_err(os_err(path))?;
                buf.clear();
            }
        }
        w.write_all(&buf).map_err(os_err(path))
    })
}

/// Most values one point may declare (PCL's largest descriptors have a few hundred).
const MAX_VALUES_PER_POINT: usize = 65_536;

struct Field {
    name: String,
    scalar: Scalar,
    count: usize,
}

/// Reads a PCD file into a cloud (see the module notes for colour and multi-count fields).
pub fn read_pcd(path: &Path) -> Result<PointCloud> {
    let data = crate::input_file::read_bytes(path)?;
    parse_pcd(&data, path)
}

/// [`read_pcd`] on bytes in memory; `path` names them in errors.
pub fn parse_pcd(data: &[u8], path: &Path) -> Result<PointCloud> {
    let mut pos = 0usize;
    let (mut names, mut sizes, mut types, mut counts) = (Vec::new(), Vec::new(), Vec::new(), None);
    let mut points: Option<usize> = None;
    let (mut width, mut height) = (None, None);
    let (mut frame_id, mut stamp_ns) = ("lidar".to_owned(), 0u64);
    // Where each header keyword's line starts, for errors about what the lines say together.
    let mut key_at: std::collections::HashMap<&str, u64> = std::collections::HashMap::new();
    let encoding = loop {
        let rest = &data[pos..];
        let len = rest
            .iter()
            .position(|&b| b == b'\n')
            .ok_or_else(|| IoError::at(path, pos as u64, "header ends without a DATA line"))?;
        let at = pos as u64;
        let line = std::str::from_utf8(&rest[..len])
            .map_err(|_| IoError::at(path, at, "header line is not text"))?;
        if let Some((i, c)) = crate::text_lines::control_character(line) {
            return Err(IoError::at(
                path,
                at + i as u64,
                format!("header holds the control character {c:?}"),
            ));
        }
        let line = line.trim();
        pos += len + 1;
        let words: Vec<&str> = line.split_whitespace().collect();
        if let Some(key) = words.first() {
            key_at.entry(*key).or_insert(at);
        }
        let bad = |what: &str| IoError::at(path, at, format!("{what}: '{line}'"));
        let number = |w: &str| w.parse::<usize>().map_err(|_| bad("bad number"));
        match words.split_first() {
            None => {}
            Some((&"#", ["fusemap", "frame_id", id])) => frame_id = (*id).to_owned(),
            Some((&"#", ["fusemap", "stamp_ns", t])) => {
                stamp_ns = t.parse().map_err(|_| bad("bad stamp"))?
            }
            Some((k, _)) if k.starts_with('#') => {}
            Some((&"VERSION", _)) | Some((&"VIEWPOINT", _)) => {}
            Some((&"FIELDS", rest)) => names = rest.iter().map(|s| (*s).to_owned()).collect(),
            Some((&"SIZE", rest)) => sizes = rest.to_vec(),
            Some((&"TYPE", rest)) => types = rest.to_vec(),
            Some((&"COUNT", rest)) => {
                counts = Some(rest.iter().map(|w| number(w)).collect::<Result<Vec<_>>>()?)
            }
            Some((&"WIDTH", [w])) => width = Some(number(w)?),
            Some((&"HEIGHT", [h])) => height = Some(number(h)?),
            Some((&"POINTS", [p])) => points = Some(number(p)?),
            Some((&"DATA", [d])) => break d.to_string(),
            _ => {
                if pos == len + 1 && !line.starts_with('#') {
                    return Err(IoError::at(path, 0, "not a PCD file (no header keywords)"));
                }
                return Err(bad("unrecognised header line"));
            }
        }
    };
    let line_of = |key: &str| key_at.get(key).copied().unwrap_or(0);
    let counts = counts.unwrap_or_else(|| vec![1; names.len()]);
    if names.is_empty()
        || sizes.len() != names.len()
        || types.len() != names.len()
        || counts.len() != names.len()
    {
        return Err(IoError::at(
            path,
            line_of("FIELDS"),
            format!(
                "FIELDS lists {}, SIZE {}, TYPE {} and COUNT {} fields: they must agree",
                names.len(),
                sizes.len(),
                types.len(),
                counts.len()
            ),
        ));
    }
    let fields = names
        .iter()
        .zip(&sizes)
        .zip(&types)
        .zip(&counts)
        .map(|(((n, s), t), &c)| {
            parse_type(t, s)
                .map(|scalar| Field {
                    name: n.clone(),
                    scalar,
                    count: c,
                })
                .ok_or_else(|| {
                    IoError::at(
                        path,
                        line_of("TYPE"),
                        format!("field '{n}': unsupported TYPE {t} SIZE {s}"),
                    )
                })
        })
        .collect::<Result<Vec<_>>>()?;
    let organised = match (width, height) {
        (Some(w), Some(h)) => Some(
            w.checked_mul(h)
                .ok_or_else(|| IoError::at(path, line_of("HEIGHT"), "WIDTH x HEIGHT overflows"))?,
        ),
        _ => None,
    };
    let n = match (points, organised) {
        (Some(p), Some(wh)) if p != wh => {
            return Err(IoError::at(
                path,
                line_of("POINTS"),
                format!(
                    "POINTS {p} disagrees with WIDTH x HEIGHT = {} x {} = {wh}",
                    width.unwrap_or(0),
                    height.unwrap_or(0)
                ),
            ));
        }
        (Some(p), _) => p,
        (None, Some(wh)) => wh,
        _ => {
            return Err(IoError::at(
                path,
                line_of("DATA"),
                "header gives neither POINTS nor WIDTH and HEIGHT",
            ));
        }
    };
    let axis = |name: &str| -> Result<(usize, usize)> {
        let mut off = 0;
        for (k, f) in fields.iter().enumerate() {
            if f.name == name {
                return Ok((k, off));
            }
            off += f.scalar.size() * f.count;
        }
        Err(IoError::at(
            path,
            line_of("FIELDS"),
            format!("no '{name}' field"),
        ))
    };
    let xyz = [axis("x")?, axis("y")?, axis("z")?];
    let values: usize = fields.iter().map(|f| f.count).sum();
    if values > MAX_VALUES_PER_POINT || fields.iter().any(|f| f.count == 0) {
        return Err(IoError::at(
            path,
            line_of("COUNT"),
            format!(
                "COUNT gives {values} values per point (1 to {MAX_VALUES_PER_POINT} per field list, none 0)"
            ),
        ));
    }
    let stride: usize = fields.iter().map(|f| f.scalar.size() * f.count).sum();
    // What the body can hold bounds the points before anything is allocated: a binary body is
    // exactly `n x stride` bytes; an ASCII value takes at least a character and a separator; a
    // compressed one at least a byte for every ~90 (LZF's largest expansion).
    let body = data.len() - pos;
    let bound = match encoding.as_str() {
        "binary" => body / stride.max(1),
        "ascii" => body.div_ceil(2) / values.max(1),
        _ => body.saturating_mul(100) / values.max(1),
    };
    if encoding == "binary" && n.checked_mul(stride) != Some(body) {
        return Err(IoError::at(
            path,
            pos as u64,
            format!(
                "{n} points of {stride} bytes need a {}-byte binary body, the file has {body} bytes after its header",
                n.saturating_mul(stride)
            ),
        ));
    }
    if n > bound {
        return Err(IoError::at(
            path,
            pos as u64,
            format!(
                "{n} points of {values} values declared, the {body}-byte body cannot hold them"
            ),
        ));
    }
    let mut builders: Vec<Vec<ColumnBuilder>> = fields
        .iter()
        .enumerate()
        .map(|(k, f)| {
            if xyz.iter().any(|(i, _)| *i == k) {
                Vec::new()
            } else {
                (0..f.count)
                    .map(|_| ColumnBuilder::new(f.scalar, n))
                    .collect()
            }
        })
        .collect();
    let mut positions = Vec::with_capacity(n);
    match encoding.as_str() {
        "binary" => {
            let r = ByteReader::at(data, pos, path);
            r.ensure(n, stride, "binary point data")?;
            for row in data[pos..pos + n * stride].chunks_exact(stride) {
                push_row(row, &fields, &xyz, &mut builders, &mut positions);
            }
        }
        "binary_compressed" => {
            let mut r = ByteReader::at(data, pos, path);
            let compressed = u32::from_le_bytes(r.array()?) as usize;
            let raw = u32::from_le_bytes(r.array()?) as usize;
            if raw != n * stride {
                return Err(IoError::at(
                    path,
                    pos as u64,
                    format!("uncompressed size {raw} != {n} points x {stride} bytes"),
                ));
            }
            let at = r.pos();
            let block = r.take(compressed)?;
            let soa = lzf_decompress(block, raw).map_err(|p| IoError::at(path, at as u64, p))?;
            // binary_compressed stores each field's values contiguously (structure of arrays).
            let mut row = vec![0u8; stride];
            let offsets: Vec<usize> = fields
                .iter()
                .scan(0, |acc, f| {
                    let o = *acc;
                    *acc += f.scalar.size() * f.count * n;
                    Some(o)
                })
                .collect();
            for i in 0..n {
                let mut o = 0;
                for (f, &start) in fields.iter().zip(&offsets) {
                    let w = f.scalar.size() * f.count;
                    row[o..o + w].copy_from_slice(&soa[start + i * w..start + (i + 1) * w]);
                    o += w;
                }
                push_row(&row, &fields, &xyz, &mut builders, &mut positions);
            }
        }
        "ascii" => {
            let text = std::str::from_utf8(&data[pos..]).map_err(|e| {
                IoError::at(
                    path,
                    (pos + e.valid_up_to()) as u64,
                    "ASCII data is not text",
                )
            })?;
            // Byte offset in the file of a line or token of the body.
            let offset = |t: &str| pos + (t.as_ptr() as usize - text.as_ptr() as usize);
            let mut lines = text.lines().filter(|l| !l.trim().is_empty());
            for i in 0..n {
                let line = lines.next().ok_or_else(|| {
                    IoError::at_text(
                        path,
                        data,
                        data.len(),
                        format!("ASCII data ends after {i} of {n} points"),
                    )
                })?;
                let mut tokens = line.split_whitespace();
                let mut p = [0f32; 3];
                for (k, f) in fields.iter().enumerate() {
                    let axis = xyz.iter().position(|(ik, _)| *ik == k);
                    // A position field has no builder; every other field one per count.
                    let slots = if axis.is_some() { 1 } else { builders[k].len() };
                    for c in 0..slots {
                        let t = tokens.next().ok_or_else(|| {
                            IoError::at_text(
                                path,
                                data,
                                offset(line) + line.len(),
                                format!("point {i}: too few values"),
                            )
                        })?;
                        let bad = || {
                            IoError::at_text(
                                path,
                                data,
                                offset(t),
                                format!("point {i}: '{t}' is not a valid {}", f.name),
                            )
                        };
                        let builder = builders[k].get_mut(c);
                        match (axis, builder) {
                            (Some(a), _) => p[a] = t.parse::<f64>().map_err(|_| bad())? as f32,
                            // PCL writes packed colour as an integer in ASCII files.
                            (None, Some(b))
                                if f.name.starts_with("rgb") && f.scalar == Scalar::F32 =>
                            {
                                let bits = t
                                    .parse::<u32>()
                                    .or_else(|_| t.parse::<f32>().map(f32::to_bits))
                                    .map_err(|_| bad())?;
                                b.push_bytes(&bits.to_le_bytes(), false);
                            }
                            (None, Some(b)) => b.push_text(t).ok_or_else(bad)?,
                            (None, None) => {}
                        }
                    }
                }
                positions.push(p);
            }
            if let Some(extra) = lines.next() {
                return Err(IoError::at_text(
                    path,
                    data,
                    offset(extra),
                    format!(
                        "ASCII data goes on after the {n} points POINTS declares: '{}'",
                        extra.chars().take(40).collect::<String>()
                    ),
                ));
            }
        }
        other => {
            return Err(IoError::at(
                path,
                line_of("DATA"),
                format!("unknown DATA encoding '{other}'"),
            ));
        }
    }
    let mut cloud = PointCloud::new(positions, frame_id, stamp_ns);
    for (f, cols) in fields.iter().zip(builders) {
        let single = cols.len() == 1;
        for (c, b) in cols.into_iter().enumerate() {
            let col = b.finish();
            let add = |cloud: &mut PointCloud, name: String, col| {
                cloud
                    .add_column(name, col)
                    .map_err(|e| IoError::content(path, e))
            };
            match (&col, single && (f.name == "rgb" || f.name == "rgba")) {
                (AttributeColumn::F32(v), true) => {
                    unpack_rgb(&mut cloud, v.iter().map(|x| x.to_bits()), path)?
                }
                (AttributeColumn::U32(v), true) => unpack_rgb(&mut cloud, v.iter().copied(), path)?,
                _ if single => add(&mut cloud, f.name.clone(), col)?,
                _ => add(&mut cloud, format!("{}_{c}", f.name), col)?,
            }
        }
    }
    Ok(cloud)
}

fn push_row(
    row: &[u8],
    fields: &[Field],
    xyz: &[(usize, usize); 3],
    builders: &mut [Vec<ColumnBuilder>],
    positions: &mut Vec<[f32; 3]>,
) {
    let mut p = [0f32; 3];
    for (a, &(k, off)) in xyz.iter().enumerate() {
        p[a] = fields[k].scalar.decode_f64(&row[off..], false) as f32;
    }
    positions.push(p);
    let mut off = 0;
    for (f, cols) in fields.iter().zip(builders.iter_mut()) {
        let s = f.scalar.size();
        for (c, b) in cols.iter_mut().enumerate() {
            b.push_bytes(&row[off + c * s..], false);
        }
        off += s * f.count;
    }
}

fn unpack_rgb(
    cloud: &mut PointCloud,
    bits: impl Iterator<Item = u32> + Clone,
    path: &Path,
) -> Result<()> {
    for (name, shift) in [(RED, 16), (GREEN, 8), (BLUE, 0)] {
        let col = AttributeColumn::U8(bits.clone().map(|b| (b >> shift) as u8).collect());
        cloud
            .add_column(name, col)
            .map_err(|e| IoError::content(path, e))?;
    }
    Ok(())
}

/// LZF decompression (Marc Lehmann's liblzf format, as PCL's `binary_compressed` uses):
/// a control byte `< 32` copies `ctrl + 1` literal bytes; otherwise the top 3 bits give a
/// back-reference length `len + 2` (7 means one more length byte follows) and the low 5 bits
/// with the next byte an offset `off + 1` back into the output.
fn lzf_decompress(input: &[u8], expected: usize) -> std::result::Result<Vec<u8>, String> {
    let mut out = Vec::with_capacity(expected);
    let mut i = 0;
    let short = || "LZF data ends in the middle of a block".to_string();
    while i < input.len() {
        let ctrl = input[i] as usize;
        i += 1;
        if ctrl < 32 {
            let run = input.get(i..i + ctrl + 1).ok_or_else(short)?;
            out.extend_from_slice(run);
            i += ctrl + 1;
        } else {
            let mut len = ctrl >> 5;
            if len == 7 {
                len += *input.get(i).ok_or_else(short)? as usize;
                i += 1;
            }
            let back = ((ctrl & 0x1f) << 8) + *input.get(i).ok_or_else(short)? as usize + 1;
            i += 1;
            if back > out.len() {
                return Err(format!(
                    "LZF back-reference {back} reaches before the start"
                ));
            }
            let start = out.len() - back;
            for k in 0..len + 2 {
                let b = out[start + k];
                out.push(b);
            }
        }
        if out.len() > expected {
            return Err(format!(
                "LZF data expands past the declared {expected} bytes"
            ));
        }
    }
    if out.len() != expected {
        return Err(format!(
            "LZF data gives {} bytes, {expected} declared",
            out.len()
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cloud() -> PointCloud {
        PointCloud::new(
            vec![[1.0, 2.0, 3.0], [-4.5, 0.25, 1e-3], [0.0; 3]],
            "lidar",
            9,
        )
        .with_column(RED, AttributeColumn::U8(vec![255, 0, 7]))
        .unwrap()
        .with_column(GREEN, AttributeColumn::U8(vec![1, 2, 3]))
        .unwrap()
        .with_column(BLUE, AttributeColumn::U8(vec![9, 8, 250]))
        .unwrap()
        .with_column("intensity", AttributeColumn::F32(vec![0.5, f32::NAN, 3.0]))
        .unwrap()
        .with_column("ring", AttributeColumn::U16(vec![1, 2, 3]))
        .unwrap()
    }

    fn assert_same(a: &PointCloud, b: &PointCloud) {
        assert_eq!(a.positions(), b.positions());
        assert_eq!(
            (a.frame_id.as_str(), a.stamp_ns),
            (b.frame_id.as_str(), b.stamp_ns)
        );
        for (name, col) in a.columns() {
            let other = b.column(name).unwrap_or_else(|| panic!("missing {name}"));
            for i in 0..a.len() {
                let (x, y) = (col.get_f64(i).unwrap(), other.get_f64(i).unwrap());
                assert!(x == y || (x.is_nan() && y.is_nan()), "{name}[{i}]");
            }
        }
    }

    #[test]
    fn ascii_and_binary_round_trips_pack_colour_like_pcl() {
        let dir = tempfile::tempdir().unwrap();
        for enc in [PcdEncoding::Ascii, PcdEncoding::Binary] {
            let f = dir.path().join("c.pcd");
            write_pcd(&f, &CloudView::from(&cloud()), enc).unwrap();
            let text = String::from_utf8_lossy(&std::fs::read(&f).unwrap()).to_string();
            assert!(text.contains("FIELDS x y z rgb intensity ring"), "{text}");
            assert_same(&cloud(), &read_pcd(&f).unwrap());
        }
    }

    #[test]
    fn binary_compressed_is_decoded() {
        // Two points, fields x y z (F4), stored column-major and LZF-compressed by hand:
        // all 24 bytes as one literal run of 24 (control byte 23).
        let xs = [1.0f32, 2.0];
        let ys = [3.0f32, 4.0];
        let zs = [5.0f32, 6.0];
        let mut soa = Vec::new();
        for v in xs.iter().chain(&ys).chain(&zs) {
            soa.extend_from_slice(&v.to_le_bytes());
        }
        let mut body = vec![23u8];
        body.extend_from_slice(&soa);
        let mut data = b"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA binary_compressed\n".to_vec();
        data.extend_from_slice(&(body.len() as u32).to_le_bytes());
        data.extend_from_slice(&24u32.to_le_bytes());
        data.extend_from_slice(&body);
        let c = parse_pcd(&data, Path::new("c.pcd")).unwrap();
        assert_eq!(c.positions(), &[[1.0, 3.0, 5.0], [2.0, 4.0, 6.0]]);
    }

    #[test]
    fn lzf_back_references_repeat_output() {
        // literal "ab", then a back-reference of length 4 at distance 2: "ababab".
        let input = [1u8, b'a', b'b', (2 << 5) as u8, 1];
        assert_eq!(lzf_decompress(&input, 6).unwrap(), b"ababab");
        assert!(lzf_decompress(&[0x20, 5], 3).is_err());
    }

    #[test]
    fn malformed_headers_and_short_bodies_are_errors() {
        let p = Path::new("bad.pcd");
        let big = b"VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nPOINTS 100000000\nDATA binary\n";
        let e = parse_pcd(big, p).unwrap_err().to_string();
        assert!(e.contains("bad.pcd") && e.contains("100000000"), "{e}");
        let e = parse_pcd(b"FIELDS x y\nSIZE 4 4\nTYPE F F\nPOINTS 0\nDATA ascii\n", p)
            .unwrap_err()
            .to_string();
        assert!(e.contains("no 'z' field"), "{e}");
        let e = parse_pcd(
            b"FIELDS x y z\nSIZE 4 4 3\nTYPE F F F\nPOINTS 0\nDATA ascii\n",
            p,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("unsupported TYPE"), "{e}");
        let e = parse_pcd(
            b"FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 2\nDATA ascii\n1 2 3\n",
            p,
        )
        .unwrap_err()
        .to_string();
        // Two points cannot fit in six bytes of ASCII: refused before reading.
        assert!(e.contains("cannot hold them"), "{e}");
        let huge_count = b"FIELDS x y z d\nSIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 4000000000\nPOINTS 0\nDATA binary\n";
        let e = parse_pcd(huge_count, p).unwrap_err().to_string();
        assert!(e.contains("values per point"), "{e}");
        let ascii_lie =
            b"FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 900000000\nDATA ascii\n1 2 3\n";
        let e = parse_pcd(ascii_lie, p).unwrap_err().to_string();
        assert!(e.contains("cannot hold them"), "{e}");
        assert!(parse_pcd(b"\x00\x01garbage", p).is_err());
        // A bad ASCII value is refused at its line and column.
        let bad_value =
            b"FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS 2\nDATA ascii\n1 2 3\n4 five 6\n";
        let e = parse_pcd(bad_value, p).unwrap_err().to_string();
        assert!(
            e.contains("at byte 63: line 7, column 3: point 1: 'five'"),
            "{e}"
        );
    }

    /// Header counts must agree with the data: more ASCII rows than POINTS, WIDTH x HEIGHT
    /// against POINTS, and an ASCII body under a binary header are errors naming both.
    #[test]
    fn header_counts_that_disagree_with_the_data_are_errors() {
        let p = Path::new("lie.pcd");
        let head = |points: usize, data: &str| {
            format!("FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nPOINTS {points}\nDATA {data}\n")
        };
        let rows: String = (0..300).map(|i| format!("{i} 0 1\n")).collect();
        let e = parse_pcd(format!("{}{rows}", head(100, "ascii")).as_bytes(), p)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("lie.pcd") && e.contains("after the 100 points"),
            "{e}"
        );
        assert_eq!(
            parse_pcd(format!("{}{rows}", head(300, "ascii")).as_bytes(), p)
                .unwrap()
                .len(),
            300
        );
        let organised = format!("WIDTH 7\nHEIGHT 3\n{}{rows}", head(300, "ascii"));
        let e = parse_pcd(organised.as_bytes(), p).unwrap_err().to_string();
        assert!(e.contains("POINTS 300") && e.contains("7 x 3 = 21"), "{e}");
        let e = parse_pcd(format!("{}{rows}", head(300, "binary")).as_bytes(), p)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("3600-byte binary body") && e.contains(&format!("{} bytes", rows.len())),
            "{e}"
        );
    }
}
