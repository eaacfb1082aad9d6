//! Library side of the `auv` package: the pipeline behind the command line, which tests and
//! other front ends (the optional viewer) reuse.
//!
//! - [`pipeline`]: one case end to end (plan → certify → track in both modes).
//! - [`report`]: the CSV files and the text of a plan.
//! - [`table`]: the column tables the CSV files, their documentation and the `--help` column
//!   lists are made from; [`outputs`]: every file the program writes (`docs/OUTPUTS.md`).
//! - [`output`]: writing outputs whole or not at all (temporary names, then rename).
//! - [`progress`]: a progress bar on a terminal, plain lines otherwise.
//! - [`paper`]: the paper's three scenarios, its published numbers and the IPOPT reference.
//! - [`bench`](mod@bench): the benchmark sweeps of `auv bench` and their tables.
//! - [`error`]: which errors are the user's fault (exit code 2).
//! - [`plots`]: figures (PNG and SVG) of plans and tracked runs.

#![deny(clippy::float_cmp)]

pub mod artifacts;
pub mod bench;
pub mod campaign;
pub mod error;
pub mod fields;
pub mod figures;
pub mod output;
pub mod outputs;
pub mod paper;
pub mod pipeline;
pub mod plots;
pub mod progress;
pub mod report;
pub mod table;
#[cfg(feature = "viewer")]
pub mod viewer;
pub mod viewer_state;
