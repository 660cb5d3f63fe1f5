//! NumPy `.npy` arrays (format versions 1 to 3 read, 1 written): complex cubes handed over from
//! Python, and fusemap's complex radar volumes written for it.
//!
//! A file is the magic `\x93NUMPY`, a version, a little-endian header length, and a Python
//! dict literal `{'descr': '<c8', 'fortran_order': False, 'shape': (a, b), }` padded with spaces
//! to a 64-byte boundary, then the raw values in C order.

use crate::atomic::{os_err, write_atomic};
use crate::{IoError, Result};
use num_complex::Complex32;
use std::io::Write;
use std::path::Path;

const MAGIC: &[u8] = b"\x93NUMPY";

/// The largest sample magnitude a radar cube may hold. An int16 ADC gives at most 32,768 and a
/// cube in volts far less; at 1e12 the f32 power of a range-Doppler or range-azimuth FFT
/// (`|sum of N samples|^2`, at most `N^2 1e24`) stays finite for FFTs of up to 1.8e7 samples,
/// where a sample of 3e38, finite itself, overflows it.
pub const MAX_SAMPLE: f32 = 1e12;

/// An array read from a `.npy` file: its shape (C order) and complex values.
#[derive(Debug, Clone, PartialEq)]
pub struct ComplexArray {
    pub shape: Vec<usize>,
    pub data: Vec<Complex32>,
}

fn header(descr: &str, shape: &[usize]) -> Vec<u8> {
    let dims: Vec<String> = shape.iter().map(usize::to_string).collect();
    let shape = match dims.len() {
        1 => format!("({},)", dims[0]),
        _ => format!("({})", dims.join(", ")),
    };
    let mut dict = format!("{{'descr': '{descr}', 'fortran_order': False, 'shape': {shape}, }}");
    let unpadded = MAGIC.len() + 2 + 2 + dict.len() + 1;
    dict.push_str(&" ".repeat((64 - unpadded % 64) % 64));
    dict.push('\n');
    let mut out = MAGIC.to_vec();
    out.extend_from_slice(&[1, 0]);
    out.extend_from_slice(&(dict.len() as u16).to_le_bytes());
    out.extend_from_slice(dict.as_bytes());
    out
}

fn write_array(path: &Path, descr: &str, shape: &[usize], values: &[u8]) -> Result<()> {
    write_atomic(path, |w| {
        w.write_all(&header(descr, shape)).map_err(os_err(path))?;
        w.write_all(values).map_err(os_err(path))
    })
}

fn check_len(path: &Path, shape: &[usize], len: usize) -> Result<()> {
    let n: usize = shape.iter().product();
    if n != len {
        return Err(IoError::format(
            path,
            format!("shape {shape:?} holds {n} values but {len} were given"),
        ));
    }
    Ok(())
}

/// Writes complex64 values (`<c8`) of the given C-order shape.
pub fn write_npy_complex(path: &Path, shape: &[usize], data: &[Complex32]) -> Result<()> {
    check_len(path, shape, data.len())?;
    let bytes: Vec<u8> = data
        .iter()
        .flat_map(|v| [v.re.to_le_bytes(), v.im.to_le_bytes()])
        .flatten()
        .collect();
    write_array(path, "<c8", shape, &bytes)
}

/// The value of `key` in the header dict, as the text up to the next top-level comma.
fn dict_value<'a>(dict: &'a str, key: &str) -> Option<&'a str> {
    let start = dict.find(&format!("'{key}'"))? + key.len() + 2;
    let rest = dict[start..].trim_start().strip_prefix(':')?.trim_start();
    let end = if rest.starts_with('(') {
        rest.find(')')? + 1
    } else {
        rest.find([',', '}'])?
    };
    Some(rest[..end].trim())
}

/// Reads a complex array: `<c8` or `<c16` (narrowed to complex64), C order.
pub fn read_npy_complex(path: &Path) -> Result<ComplexArray> {
    let raw = crate::input_file::read_bytes(path)?;
    if raw.len() < 10 || &raw[..6] != MAGIC {
        return Err(IoError::at(
            path,
            0,
            "not a .npy file (no \\x93NUMPY magic)",
        ));
    }
    // Everything else is about the header dictionary, which starts at byte 10 or 12.
    let header_at = if raw[6] == 1 { 10 } else { 12 };
    let bad = |m: String| IoError::at(path, header_at, m);
    let (len, start) = match raw[6] {
        1 => (u16::from_le_bytes([raw[8], raw[9]]) as usize, 10),
        2 | 3 if raw.len() >= 12 => (
            u32::from_le_bytes([raw[8], raw[9], raw[10], raw[11]]) as usize,
            12,
        ),
        v => {
            return Err(IoError::at(
                path,
                6,
                format!("unsupported .npy version {v}"),
            ));
        }
    };
    let dict = raw
        .get(start..start + len)
        .and_then(|h| std::str::from_utf8(h).ok())
        .ok_or_else(|| bad("the header is cut short or not text".into()))?;
    let descr = dict_value(dict, "descr").unwrap_or("?").trim_matches('\'');
    let width = match descr {
        "<c8" => 8,
        "<c16" => 16,
        other => {
            return Err(bad(format!(
                "dtype {other}: a complex cube must be complex64 (<c8) or complex128 (<c16)"
            )));
        }
    };
    if dict_value(dict, "fortran_order") != Some("False") {
        return Err(bad(
            "Fortran-ordered arrays are not read; save with np.ascontiguousarray".into(),
        ));
    }
    let shape_text = dict_value(dict, "shape").ok_or_else(|| bad("no shape".into()))?;
    let shape = shape_text
        .trim_matches(|c| c == '(' || c == ')')
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| s.parse::<usize>())
        .collect::<std::result::Result<Vec<_>, _>>()
        .map_err(|_| bad(format!("shape {shape_text} is not a tuple of sizes")))?;
    let body = &raw[start + len..];
    shape
        .iter()
        .try_fold(1usize, |a, &b| a.checked_mul(b))
        .filter(|n| n.checked_mul(width) == Some(body.len()))
        .ok_or_else(|| {
            bad(format!(
                "shape {shape:?} of {descr} needs {} bytes of data, the file has {}",
                shape.iter().product::<usize>().saturating_mul(width),
                body.len()
            ))
        })?;
    let data = if width == 8 {
        body.chunks_exact(8)
            .map(|c| {
                Complex32::new(
                    f32::from_le_bytes([c[0], c[1], c[2], c[3]]),
                    f32::from_le_bytes([c[4], c[5], c[6], c[7]]),
                )
            })
            .collect::<Vec<_>>()
    } else {
        body.chunks_exact(16)
            .map(|c| {
                let f =
                    |o: usize| f64::from_le_bytes(c[o..o + 8].try_into().unwrap_or([0; 8])) as f32;
                Complex32::new(f(0), f(8))
            })
            .collect()
    };
    let sane = |v: f32| v.abs() <= MAX_SAMPLE;
    if let Some(i) = data.iter().position(|c| !(sane(c.re) && sane(c.im))) {
        return Err(IoError::at(
            path,
            (start + len + i * width) as u64,
            format!(
                "sample {i} is {}: a radar cube holds finite samples of at most {MAX_SAMPLE:e}",
                data[i]
            ),
        ));
    }
    Ok(ComplexArray { shape, data })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn complex_arrays_round_trip_and_bad_files_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.npy");
        let data: Vec<Complex32> = (0..24).map(|i| Complex32::new(i as f32, -0.5)).collect();
        write_npy_complex(&p, &[2, 3, 4], &data).unwrap();
        let raw = std::fs::read(&p).unwrap();
        // The header is padded to 64 bytes, as NumPy requires.
        let hlen = u16::from_le_bytes([raw[8], raw[9]]) as usize;
        assert_eq!((10 + hlen) % 64, 0);
        let back = read_npy_complex(&p).unwrap();
        assert_eq!(back.shape, vec![2, 3, 4]);
        assert_eq!(back.data, data);
        // Truncated data names both sizes.
        std::fs::write(&p, &raw[..raw.len() - 8]).unwrap();
        let e = read_npy_complex(&p).unwrap_err().to_string();
        assert!(e.contains("192 bytes") && e.contains("184"), "{e}");
        // A float array is not a complex cube.
        write_array(&p, "<f4", &[3], &[0; 12]).unwrap();
        let e = read_npy_complex(&p).unwrap_err().to_string();
        assert!(e.contains("<f4"), "{e}");
        std::fs::write(&p, b"garbage").unwrap();
        let e = read_npy_complex(&p).unwrap_err().to_string();
        assert!(e.contains("at byte 0") && e.contains("magic"), "{e}");
        // A NaN sample is refused at its byte offset.
        let mut nan = data.clone();
        nan[5].im = f32::NAN;
        write_npy_complex(&p, &[2, 3, 4], &nan).unwrap();
        let e = read_npy_complex(&p).unwrap_err().to_string();
        assert!(e.contains(&format!("at byte {}", 10 + hlen + 5 * 8)), "{e}");
        // So is a finite sample too large for the FFTs' f32 power (found by the CLI fuzz
        // campaign: "power array: holds non-finite values", naming no file).
        nan[5].im = 3e38;
        write_npy_complex(&p, &[2, 3, 4], &nan).unwrap();
        let e = read_npy_complex(&p).unwrap_err().to_string();
        assert!(e.contains("sample 5") && e.contains("at most 1e12"), "{e}");
        assert!(write_npy_complex(&p, &[4], &data[..1]).is_err());
    }
}
