//! A bounds-checked walk over the messages of an MCAP file.
//!
//! The `mcap` crate's message stream sizes buffers from lengths read out of decompressed chunk
//! data before the chunk's CRC is checked, so a corrupted file can make it request exabytes and
//! abort the process. fusemap reads its maps through this walker instead: every length is
//! checked against the bytes that hold it, a chunk's uncompressed size is bounded by what its
//! compressed bytes could produce, and the chunk CRC is verified before any record in it is used.
//! The `mcap` crate still parses the summary section, but it sizes strings and maps there
//! from their declared lengths too, so [`check_summary`] walks it first with the same checks.

use crate::{IoError, Result};
use std::collections::HashMap;
use std::path::Path;

const OP_FOOTER: u8 = 0x02;
const OP_SCHEMA: u8 = 0x03;
const OP_CHANNEL: u8 = 0x04;
const OP_MESSAGE: u8 = 0x05;
const OP_CHUNK: u8 = 0x06;
const OP_DATA_END: u8 = 0x0F;
const OP_METADATA_INDEX: u8 = 0x0D;
/// Opcode, length, summary start, summary offset start, CRC.
const FOOTER_LEN: usize = 1 + 8 + 8 + 8 + 4;

/// Largest expansion of a zstd stream: a 3-byte block header can stand for a whole 128 KiB
/// block, so no chunk can decompress to more than about 44,000 times its stored size.
const MAX_EXPANSION: u64 = 44_000;

/// Little-endian reads that fail instead of panicking.
struct Cursor<'a> {
    b: &'a [u8],
    at: usize,
}

impl<'a> Cursor<'a> {
    fn take(&mut self, n: usize) -> Option<&'a [u8]> {
        let s = self.b.get(self.at..self.at.checked_add(n)?)?;
        self.at += n;
        Some(s)
    }
    fn u16(&mut self) -> Option<u16> {
        Some(u16::from_le_bytes(self.take(2)?.try_into().ok()?))
    }
    fn u32(&mut self) -> Option<u32> {
        Some(u32::from_le_bytes(self.take(4)?.try_into().ok()?))
    }
    fn u64(&mut self) -> Option<u64> {
        Some(u64::from_le_bytes(self.take(8)?.try_into().ok()?))
    }
    fn string(&mut self) -> Option<&'a str> {
        std::str::from_utf8(self.bytes()?).ok()
    }
    /// A `u32`-length-prefixed byte field (a schema's data, a map's entries).
    fn bytes(&mut self) -> Option<&'a [u8]> {
        let n = self.u32()? as usize;
        self.take(n)
    }
    /// Next record `(opcode, body)`, `None` at the end, `Err` when the length overruns.
    fn record(&mut self) -> std::result::Result<Option<(u8, &'a [u8])>, String> {
        if self.at >= self.b.len() {
            return Ok(None);
        }
        let start = self.at;
        let op = self.take(1).ok_or("record header runs past the end")?[0];
        let len = self.u64().ok_or("record header runs past the end")?;
        let body = usize::try_from(len)
            .ok()
            .and_then(|l| self.take(l))
            .ok_or_else(|| {
                format!("record at byte {start} declares {len} bytes, more than remain")
            })?;
        Ok(Some((op, body)))
    }
}

/// Checks that the file ends in a footer and the end magic, that the footer points at a
/// summary section, and that every length inside the summary's schema, channel and
/// metadata-index records fits its record, before the `mcap` crate allocates by them. Returns
/// the summary's offset. fusemap reads MCAP by its summary, so a file without one (truncated,
/// or never finished by its writer) is refused here, at the offset where the end was expected.
pub(crate) fn check_summary(data: &[u8], path: &Path) -> Result<u64> {
    let n = data.len();
    let magic = mcap::MAGIC.len();
    if n < 2 * magic + FOOTER_LEN {
        return Err(IoError::at(
            path,
            n as u64,
            format!("{n} bytes: too short for an MCAP file with a footer"),
        ));
    }
    if !data.ends_with(mcap::MAGIC) {
        return Err(IoError::at(
            path,
            (n - magic) as u64,
            "no MCAP end magic (the file is truncated, or its writer never finished it)",
        ));
    }
    let footer_at = n - magic - FOOTER_LEN;
    let f = &data[footer_at..n - magic];
    if f[0] != OP_FOOTER {
        return Err(IoError::at(
            path,
            footer_at as u64,
            format!("opcode {:#04x} where the footer record should be", f[0]),
        ));
    }
    let start = u64::from_le_bytes(f[9..17].try_into().unwrap_or([0; 8]));
    if start == 0 {
        return Err(IoError::at(
            path,
            footer_at as u64 + 9,
            "the footer points at no summary section (fusemap reads MCAP by its summary)",
        ));
    }
    let section = usize::try_from(start)
        .ok()
        .filter(|&s| s <= footer_at)
        .and_then(|s| data.get(s..footer_at))
        .ok_or_else(|| {
            IoError::at(
                path,
                footer_at as u64,
                format!("the footer puts the summary at byte {start}, past the footer"),
            )
        })?;
    let mut c = Cursor { b: section, at: 0 };
    loop {
        let at = start + c.at as u64;
        let bad = |p: String| IoError::at(path, at, format!("summary: {p}"));
        let Some((op, body)) = c.record().map_err(bad)? else {
            break;
        };
        let mut r = Cursor { b: body, at: 0 };
        let fits = match op {
            OP_SCHEMA => r.u16().and(r.string()).and(r.string()).and(r.bytes()),
            OP_CHANNEL => r
                .u16()
                .and(r.u16())
                .and(r.string())
                .and(r.string())
                .and(r.bytes()),
            OP_METADATA_INDEX => r.u64().and(r.u64()).and(r.string()).map(str::as_bytes),
            _ => Some(&[][..]),
        };
        if fits.is_none() {
            return Err(bad(format!(
                "record of opcode {op:#04x} declares a string or map longer than its {} bytes",
                body.len()
            )));
        }
    }
    Ok(start)
}

/// What a message's channel says of it.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct Channel {
    pub topic: String,
    /// `protobuf`, `cdr`, `json`, ...
    pub message_encoding: String,
    /// The schema's name (`foxglove.PointCloud`, `sensor_msgs/msg/PointCloud2`), empty
    /// when the channel has none.
    pub schema: String,
}

/// Schemas by id, then channels by id, as the file declares them.
#[derive(Default)]
struct Declared {
    schemas: HashMap<u16, String>,
    channels: HashMap<u16, Channel>,
}

/// Calls `f(channel, sequence, payload)` for every message in file order.
pub(crate) fn for_each_message(
    data: &[u8],
    path: &Path,
    mut f: impl FnMut(&Channel, u32, &[u8]) -> Result<()>,
) -> Result<()> {
    let mut declared = Declared::default();
    let mut top = Cursor {
        b: data,
        at: mcap::MAGIC.len(),
    };
    loop {
        let at = top.at as u64;
        let bad = |p: String| IoError::at(path, at, p);
        let Some((op, body)) = top.record().map_err(bad)? else {
            break;
        };
        match op {
            OP_CHUNK => {
                let records = decompress_chunk(body).map_err(bad)?;
                let mut inner = Cursor { b: &records, at: 0 };
                while let Some((op, rec)) = inner
                    .record()
                    .map_err(|p| bad(format!("inside chunk: {p}")))?
                {
                    handle(op, rec, &mut declared, &mut f)
                        .map_err(|p| bad(format!("inside chunk: {p}")))??;
                }
            }
            OP_DATA_END | OP_FOOTER => break,
            _ => handle(op, body, &mut declared, &mut f).map_err(bad)??,
        }
    }
    Ok(())
}

/// Registers a schema or a channel or delivers a message; other records are skipped.
fn handle<F: FnMut(&Channel, u32, &[u8]) -> Result<()>>(
    op: u8,
    body: &[u8],
    declared: &mut Declared,
    f: &mut F,
) -> std::result::Result<Result<()>, String> {
    let mut c = Cursor { b: body, at: 0 };
    match op {
        OP_SCHEMA => {
            let id = c.u16().ok_or("schema record is cut short")?;
            let name = c.string().ok_or("schema name is cut short or not UTF-8")?;
            declared.schemas.insert(id, name.to_owned());
            Ok(Ok(()))
        }
        OP_CHANNEL => {
            let id = c.u16().ok_or("channel record is cut short")?;
            let schema = c.u16().ok_or("channel record is cut short")?;
            let topic = c
                .string()
                .ok_or("channel topic is cut short or not UTF-8")?;
            let message_encoding = c
                .string()
                .ok_or("channel message encoding is cut short or not UTF-8")?;
            let channel = Channel {
                topic: topic.to_owned(),
                message_encoding: message_encoding.to_owned(),
                schema: declared.schemas.get(&schema).cloned().unwrap_or_default(),
            };
            declared.channels.insert(id, channel);
            Ok(Ok(()))
        }
        OP_MESSAGE => {
            let id = c.u16().ok_or("message record is cut short")?;
            let sequence = c.u32().ok_or("message record is cut short")?;
            c.take(16).ok_or("message record is cut short")?;
            let channel = declared
                .channels
                .get(&id)
                .ok_or_else(|| format!("message on unknown channel {id}"))?;
            Ok(f(channel, sequence, &body[c.at..]))
        }
        _ => Ok(Ok(())),
    }
}

/// The records of a chunk, decompressed and CRC-checked.
fn decompress_chunk(body: &[u8]) -> std::result::Result<Vec<u8>, String> {
    let mut c = Cursor { b: body, at: 0 };
    let short = || "chunk header is cut short".to_string();
    c.take(16).ok_or_else(short)?;
    let uncompressed = c.u64().ok_or_else(short)?;
    let crc = c.u32().ok_or_else(short)?;
    let compression = c.string().ok_or_else(short)?;
    let stored_len = c.u64().ok_or_else(short)?;
    let stored = usize::try_from(stored_len)
        .ok()
        .and_then(|n| c.take(n))
        .ok_or_else(|| format!("chunk declares {stored_len} stored bytes, more than it holds"))?;
    let records = match compression {
        "" if uncompressed == stored_len => stored.to_vec(),
        "zstd" if uncompressed <= stored_len.saturating_mul(MAX_EXPANSION) => {
            zstd::bulk::decompress(stored, uncompressed as usize)
                .map_err(|e| format!("zstd chunk: {e}"))?
        }
        "" | "zstd" => {
            return Err(format!(
                "chunk declares {uncompressed} uncompressed bytes from {stored_len} stored bytes, which cannot be"
            ));
        }
        other => {
            return Err(format!(
                "chunks compressed with '{other}' are not supported (zstd or none)"
            ));
        }
    };
    if records.len() as u64 != uncompressed {
        return Err(format!(
            "chunk decompresses to {} bytes, {uncompressed} declared",
            records.len()
        ));
    }
    if crc != 0 && crc32fast::hash(&records) != crc {
        return Err("chunk CRC does not match its content".into());
    }
    Ok(records)
}
