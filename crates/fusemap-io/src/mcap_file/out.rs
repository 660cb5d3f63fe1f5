//! Pieces shared by fusemap's MCAP writers.

use crate::{IoError, Result};
use foxglove::Encode;
use foxglove::schemas::Timestamp;
use std::collections::BTreeMap;
use std::io::{Seek, Write};
use std::path::Path;

/// A Foxglove timestamp from nanoseconds (refused past the year 2106).
pub(crate) fn stamp(path: &Path, ns: u64) -> Result<Timestamp> {
    Timestamp::new_checked((ns / 1_000_000_000) as u32, (ns % 1_000_000_000) as u32)
        .filter(|_| ns / 1_000_000_000 <= u64::from(u32::MAX))
        .ok_or_else(|| {
            IoError::format(
                path,
                format!("time {ns} ns does not fit a Foxglove timestamp"),
            )
        })
}

/// An MCAP writer with the error mapping and message sequencing fusemap's files share.
pub(crate) struct Out<'a, W: Write + Seek> {
    pub w: mcap::Writer<W>,
    pub path: &'a Path,
    pub sequence: u32,
}

impl<'a, W: Write + Seek> Out<'a, W> {
    /// Starts an MCAP file on `file` (named `path` in errors): zstd chunks at level 1, which on
    /// point data compresses within 10 % of the default level 3 at about 1.5x the speed
    /// (docs/benchmarks.md); export is on the user's critical path.
    pub fn create(file: W, path: &'a Path) -> Result<Self> {
        let w = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .compression_level(1)
            .profile("")
            .library(format!("fusemap {}", env!("CARGO_PKG_VERSION")))
            .create(file)
            .map_err(|e| IoError::format(path, format!("starting MCAP: {e}")))?;
        Ok(Out {
            w,
            path,
            sequence: 0,
        })
    }

    pub fn err(&self) -> impl Fn(mcap::McapError) -> IoError + '_ {
        |e| IoError::format(self.path, format!("writing MCAP: {e}"))
    }

    pub fn channel<M: Encode>(&mut self, topic: &str) -> Result<u16> {
        let schema = M::get_schema()
            .ok_or_else(|| IoError::format(self.path, "message type without schema"))?;
        let sid = self
            .w
            .add_schema(&schema.name, &schema.encoding, &schema.data)
            .map_err(self.err())?;
        self.w
            .add_channel(sid, topic, &M::get_message_encoding(), &BTreeMap::new())
            .map_err(self.err())
    }

    pub fn message(&mut self, channel_id: u16, log_time: u64, data: &[u8]) -> Result<()> {
        self.sequence += 1;
        let header = mcap::records::MessageHeader {
            channel_id,
            sequence: self.sequence,
            log_time,
            publish_time: log_time,
        };
        self.w
            .write_to_known_channel(&header, data)
            .map_err(self.err())
    }

    pub fn encoded<M: Encode>(&mut self, channel_id: u16, log_time: u64, msg: &M) -> Result<()> {
        let mut buf = Vec::with_capacity(msg.encoded_len().unwrap_or(1024));
        msg.encode(&mut buf)
            .map_err(|e| IoError::format(self.path, format!("encoding a message: {e}")))?;
        self.message(channel_id, log_time, &buf)
    }
}
