//! One module per subcommand.

pub mod inspect;
pub mod render;
pub mod view;

/// The error type of the CLI: anything printable on one line.
pub type CliError = Box<dyn std::error::Error + Send + Sync>;
