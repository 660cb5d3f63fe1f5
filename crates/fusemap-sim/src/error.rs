//! The error type of fusemap-sim.

/// What a simulation can fail on.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// The scene file is malformed or describes something impossible; names the file and item.
    #[error("{file}: {problem}")]
    Scene { file: String, problem: String },
    #[error(transparent)]
    Io(#[from] fusemap_io::IoError),
    #[error(transparent)]
    Core(#[from] fusemap_core::CoreError),
    #[error("{}: {error}", path.display())]
    Os {
        path: std::path::PathBuf,
        error: std::io::Error,
    },
}

impl SimError {
    /// A scene error.
    pub fn scene(file: &str, problem: impl Into<String>) -> Self {
        SimError::Scene {
            file: file.to_owned(),
            problem: problem.into(),
        }
    }
}

/// Result with [`SimError`].
pub type Result<T, E = SimError> = std::result::Result<T, E>;
