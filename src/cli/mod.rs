//! One module per subcommand, and what they share: the loading flags ([`load_args`]) and
//! the success report of `render` and `convert` ([`report`]).

pub mod completions;
pub mod convert;
pub mod inspect;
pub mod joints;
pub mod load_args;
pub mod render;
pub mod report;
#[cfg(feature = "viewer")]
pub mod view;

/// The error type of the CLI: anything printable on one line.
pub type CliError = Box<dyn std::error::Error + Send + Sync>;
