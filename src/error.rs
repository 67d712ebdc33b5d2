//! The library's error type: every variant renders as one line that says what was wrong,
//! where, and what is allowed.

use std::path::PathBuf;

/// A glint error. `Display` is a single line, suitable for stderr.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A datapath config that cannot be built (names the field and what is allowed).
    #[error("config {origin}: {msg}")]
    Config {
        /// The config's name or path.
        origin: String,
        /// What is wrong and what is allowed.
        msg: String,
    },
    /// An input value out of range (names the input, its value and the allowed range).
    #[error("{0}")]
    Input(String),
    /// A file that cannot be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// Anything else the user asked for that cannot be done, with the reason.
    #[error("{0}")]
    Invalid(String),
}

impl Error {
    /// A config error for the config named `origin`.
    pub fn config(origin: impl Into<String>, msg: impl Into<String>) -> Error {
        Error::Config {
            origin: origin.into(),
            msg: msg.into(),
        }
    }

    /// An I/O error with the path it happened on.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Error {
        Error::Io {
            path: path.into(),
            source,
        }
    }
}

/// `Result` with [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
