//! Why a command failed.

/// Flags that do not go together (exit code 2, as clap's own errors) or a
/// failure while running (exit code 1, the message after `error: `).
pub(crate) enum Failure {
    Usage(clap::Error),
    Message(String),
}

impl From<String> for Failure {
    fn from(message: String) -> Self {
        Failure::Message(message)
    }
}
