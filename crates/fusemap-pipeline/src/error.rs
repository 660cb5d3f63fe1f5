//! The error type of fusemap-pipeline.

/// What a job can fail on.
#[derive(Debug, thiserror::Error)]
pub enum PipelineError {
    #[error(transparent)]
    Io(#[from] fusemap_io::IoError),
    #[error(transparent)]
    Core(#[from] fusemap_core::CoreError),
    #[error("{}: {error}", path.display())]
    Os {
        path: std::path::PathBuf,
        error: std::io::Error,
    },
    #[error("{0}")]
    Invalid(String),
}

/// Result with [`PipelineError`].
pub type Result<T, E = PipelineError> = std::result::Result<T, E>;
