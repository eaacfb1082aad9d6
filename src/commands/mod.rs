//! One module per `auv` subcommand.
//!
//! Each module exposes an `Args` struct (`clap::Args`, its doc comments are the help text)
//! and `run(&Args) -> anyhow::Result<crate::exit::Status>`. Adding a command means one file
//! here, one variant in `Command` and one match arm in `main.rs`.

pub mod args;
pub mod bench;
pub mod campaign;
pub mod check;
pub mod paper;
pub mod plan;
pub mod run;
pub mod view;
