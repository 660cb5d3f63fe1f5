//! A bounds-checked reader over a file held in memory, reporting offsets in its errors.

use crate::{IoError, Result};
use std::path::Path;

/// Reads little- or big-endian scalars from a byte slice; every read past the end is an error
/// naming the file and offset instead of a panic.
pub(crate) struct ByteReader<'a> {
    data: &'a [u8],
    pos: usize,
    file: &'a Path,
}

impl<'a> ByteReader<'a> {
    pub fn at(data: &'a [u8], pos: usize, file: &'a Path) -> Self {
        ByteReader { data, pos, file }
    }

    /// The file the bytes came from.
    pub fn file(&self) -> &'a Path {
        self.file
    }

    /// Current offset.
    pub fn pos(&self) -> usize {
        self.pos
    }

    /// Bytes left.
    pub fn remaining(&self) -> usize {
        self.data.len().saturating_sub(self.pos)
    }

    /// The next `n` bytes.
    pub fn take(&mut self, n: usize) -> Result<&'a [u8]> {
        if n > self.remaining() {
            return Err(IoError::at(
                self.file,
                self.pos as u64,
                format!(
                    "file ends early: {n} bytes needed, {} left",
                    self.remaining()
                ),
            ));
        }
        let s = &self.data[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }

    /// The next `N` bytes as an array.
    pub fn array<const N: usize>(&mut self) -> Result<[u8; N]> {
        let s = self.take(N)?;
        let mut a = [0u8; N];
        a.copy_from_slice(s);
        Ok(a)
    }

    /// Fails unless at least `count * size` more bytes exist (checked before allocating).
    pub fn ensure(&self, count: usize, size: usize, what: &str) -> Result<()> {
        let need = count.checked_mul(size);
        match need {
            Some(n) if n <= self.remaining() => Ok(()),
            _ => Err(IoError::at(
                self.file,
                self.pos as u64,
                format!(
                    "{what}: {count} x {size} bytes declared, only {} bytes left in the file",
                    self.remaining()
                ),
            )),
        }
    }
}
