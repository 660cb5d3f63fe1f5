//! The error type of fusemap-io: every error names the file and, where it applies, the byte
//! offset at which the problem was found.

use std::path::{Path, PathBuf};

/// What went wrong reading or writing a file.
#[derive(Debug, thiserror::Error)]
pub enum IoError {
    /// The operating system refused (missing file, permissions, full disk).
    #[error("{}: {error}", file.display())]
    Os {
        file: PathBuf,
        error: std::io::Error,
    },
    /// The file's content is malformed.
    #[error("{}: {}{problem}", file.display(), offset.map(|o| format!("at byte {o}: ")).unwrap_or_default())]
    Format {
        file: PathBuf,
        offset: Option<u64>,
        problem: String,
    },
    /// The file parsed but its content breaks a map invariant; `problem` names the file.
    #[error("{problem}")]
    Content { file: PathBuf, problem: String },
    /// The file name does not say which format to use.
    #[error("{}: unknown format (expected one of {expected})", file.display())]
    UnknownFormat { file: PathBuf, expected: String },
}

impl IoError {
    /// A format error at a byte offset.
    pub fn at(file: &Path, offset: u64, problem: impl Into<String>) -> Self {
        IoError::Format {
            file: file.to_owned(),
            offset: Some(offset),
            problem: problem.into(),
        }
    }

    /// A format error at byte `offset` of the text file `file` whose bytes are `text`: the
    /// message also gives the line and column.
    pub fn at_text(file: &Path, text: &[u8], offset: usize, problem: impl AsRef<str>) -> Self {
        let (line, column) = fusemap_core::regular_file::line_column(text, offset);
        IoError::at(
            file,
            offset as u64,
            format!("line {line}, column {column}: {}", problem.as_ref()),
        )
    }

    /// A format error not tied to one offset.
    pub fn format(file: &Path, problem: impl Into<String>) -> Self {
        IoError::Format {
            file: file.to_owned(),
            offset: None,
            problem: problem.into(),
        }
    }

    /// An operating-system error on a file.
    pub fn os(file: &Path, error: std::io::Error) -> Self {
        IoError::Os {
            file: file.to_owned(),
            error,
        }
    }

    /// A map-invariant error found in a file (the file is named once, however the core error
    /// was phrased).
    pub fn content(file: &Path, source: fusemap_core::CoreError) -> Self {
        let name = file.display().to_string();
        let problem = source.to_string();
        let problem = if problem.contains(&name) {
            problem
        } else {
            format!("{name}: {problem}")
        };
        IoError::Content {
            file: file.to_owned(),
            problem,
        }
    }
}

/// Result with [`IoError`].
pub type Result<T, E = IoError> = std::result::Result<T, E>;
