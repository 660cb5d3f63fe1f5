//! fusemap's fuzz targets. Each [`Target`] is one reader of user files (PCD, PLY, glb, MCAP,
//! NumPy, DCA1000, LabelMe, TUM, CSV detection frames, KITTI, TOML configurations), a valid
//! seed file for it, and the properties every input must keep:
//!
//! - the reader returns, without panicking (the harness fails on a panic);
//! - an error names the file it refuses;
//! - a value it accepts holds no non-finite number where the format forbids one;
//! - for formats that record their own sizes (binary PLY and PCD, glb, MCAP, npy), a file
//!   whose bytes were moved (inserted, deleted, cut, duplicated) to another length is refused
//!   or read as the seed's data, never as other data.
//!
//! `tests/targets.rs` drives every target with [`mutate::Op`] sequences from proptest, on
//! stable Rust and without libFuzzer; `FUSEMAP_FUZZ_CASES` sets the cases per target.

pub mod mutate;
mod seeds;
mod targets;

use std::path::Path;

/// What a reader made of a file.
pub enum Reading {
    /// It accepted the file: `digest` is its value in a comparable form, `problem` what is
    /// wrong with the value (a non-finite position, say), if anything.
    Value {
        digest: String,
        problem: Option<String>,
    },
    /// It refused the file with this message.
    Refused(String),
}

impl Reading {
    /// A reading of `value` (its `Debug` form is the digest) with a check of the value.
    fn of<T: std::fmt::Debug, E: std::fmt::Display>(
        value: Result<T, E>,
        problem: impl FnOnce(&T) -> Option<String>,
    ) -> Reading {
        match value {
            Ok(v) => Reading::Value {
                problem: problem(&v),
                digest: format!("{v:?}"),
            },
            Err(e) => Reading::Refused(e.to_string()),
        }
    }
}

/// One reader under test.
pub struct Target {
    pub name: &'static str,
    /// The case file's name: its extension picks the reader, and errors must name it.
    pub file: &'static str,
    /// Whether the format records its sizes, so that a length change is detectable.
    pub sized: bool,
    /// Where the sized part of a seed starts (after a free-text header such as PLY's, whose
    /// comments and names can change length without being damage).
    sized_from: fn(&[u8]) -> usize,
    seed: fn() -> Vec<u8>,
    read: fn(&Path) -> Reading,
}

/// Every target.
pub fn targets() -> Vec<Target> {
    targets::all()
}

/// The target called `name`.
pub fn target(name: &str) -> Option<Target> {
    targets().into_iter().find(|t| t.name == name)
}

impl Target {
    /// The valid seed file.
    pub fn seed(&self) -> Vec<u8> {
        (self.seed)()
    }

    /// Reads `bytes` as this target's file, in a fresh temporary folder.
    pub fn read(&self, bytes: &[u8]) -> Reading {
        let dir = tempfile::tempdir().expect("a temporary folder");
        let path = dir.path().join(self.file);
        std::fs::write(&path, bytes).expect("the case file is written");
        (self.read)(&path)
    }

    /// Checks the properties on `bytes`, made from the seed by mutations; `moved_only` says
    /// that they only moved bytes (no value edited in place).
    pub fn check(&self, bytes: &[u8], moved_only: bool) -> Result<(), String> {
        let seed = self.seed();
        let corrupt = moved_only
            && bytes.len() != seed.len()
            && bytes.starts_with(&seed[..(self.sized_from)(&seed)]);
        match self.read(bytes) {
            Reading::Refused(message) if !message.contains(self.file) => Err(format!(
                "{}: the error does not name the file: {message}",
                self.name
            )),
            Reading::Refused(_) => Ok(()),
            Reading::Value {
                problem: Some(p), ..
            } => Err(format!("{}: accepted a bad value: {p}", self.name)),
            Reading::Value { digest, .. } if self.sized && corrupt => match self.read(&seed) {
                Reading::Value { digest: seed, .. } if seed == digest => Ok(()),
                _ => Err(format!(
                    "{}: a file of changed length was read as other data",
                    self.name
                )),
            },
            Reading::Value { .. } => Ok(()),
        }
    }
}

/// After the first `marker` line of `seed` (0 where there is none).
fn after(seed: &[u8], marker: &[u8]) -> usize {
    seed.windows(marker.len())
        .position(|w| w == marker)
        .map_or(0, |i| i + marker.len())
}

/// The first non-finite `f32` triple in `positions`, described.
fn non_finite_position(positions: &[[f32; 3]]) -> Option<String> {
    positions
        .iter()
        .position(|p| p.iter().any(|v| !v.is_finite()))
        .map(|i| format!("point {i} at {:?}", positions[i]))
}

/// Whether a `Debug` form holds a non-finite number (`NaN`, `inf` or `-inf` as a word,
/// outside quoted strings).
fn non_finite_number(debug: &str) -> Option<String> {
    debug
        .split('"')
        .step_by(2)
        .flat_map(|unquoted| unquoted.split(|c: char| !c.is_ascii_alphanumeric()))
        .find(|w| *w == "NaN" || *w == "inf")
        .map(|w| format!("a value {w} in {}", &debug[..debug.len().min(200)]))
}

/// One libFuzzer case: `bytes` read by the target called `name`, panicking (which libFuzzer
/// records as a crash, with the input saved under `fuzz/artifacts/`) where a property fails.
/// Bytes from libFuzzer are not known to be moves of the seed, so the length property is not
/// checked here; the proptest harness checks it.
pub fn fuzz_one(name: &str, bytes: &[u8]) {
    let target = target(name).unwrap_or_else(|| panic!("no fuzz target called {name}"));
    if let Err(problem) = target.check(bytes, false) {
        panic!("{problem}");
    }
}

/// Writes every target's seed to `corpus/<name>/seed`, the starting corpus of `cargo fuzz`.
pub fn write_corpus(corpus: &Path) -> std::io::Result<()> {
    for t in targets() {
        let dir = corpus.join(t.name);
        std::fs::create_dir_all(&dir)?;
        std::fs::write(dir.join("seed"), t.seed())?;
    }
    Ok(())
}
