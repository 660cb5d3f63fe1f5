//! The error type of fusemap-core.

/// Everything a core constructor or lookup can refuse.
#[derive(Debug, thiserror::Error)]
pub enum CoreError {
    /// A frame name that the frame tree does not hold.
    #[error("unknown frame '{0}'")]
    UnknownFrame(String),
    /// Adding a transform would close a loop or give a frame a second parent.
    #[error("frame tree: {0}")]
    FrameTree(String),
    /// A timed transform was looked up without a time, or outside its samples.
    #[error("frame '{frame}': {problem}")]
    Timed { frame: String, problem: String },
    /// Columns of different lengths, or a shape that does not match the data.
    #[error("{what}: length {got}, expected {expected}")]
    Length {
        what: String,
        got: usize,
        expected: usize,
    },
    /// A value that breaks an invariant, with the input it came from.
    #[error("{source_name}: {problem}")]
    Invalid {
        source_name: String,
        problem: String,
    },
    /// A plug-in name the registry does not know for this role.
    #[error("no {role} plug-in named '{name}' (known: {known})")]
    UnknownPlugin {
        role: &'static str,
        name: String,
        known: String,
    },
    /// The plug-in's TOML table did not parse into its parameters.
    #[error("{role} plug-in '{name}': bad parameters: {problem}")]
    BadParameters {
        role: &'static str,
        name: String,
        problem: String,
    },
    /// A numerical procedure could not produce an answer (singular fit, no convergence, ...).
    #[error("{0}")]
    Numerical(String),
}

impl CoreError {
    /// Shorthand for [`CoreError::Invalid`].
    pub fn invalid(source_name: impl Into<String>, problem: impl Into<String>) -> Self {
        CoreError::Invalid {
            source_name: source_name.into(),
            problem: problem.into(),
        }
    }

    /// Shorthand for [`CoreError::Length`].
    pub fn length(what: impl Into<String>, got: usize, expected: usize) -> Self {
        CoreError::Length {
            what: what.into(),
            got,
            expected,
        }
    }
}

/// Result with [`CoreError`].
pub type Result<T, E = CoreError> = std::result::Result<T, E>;
