//! Library side of the `auv` package: the parts of the command line that tests and other
//! front ends (the optional viewer) reuse.
//!
//! - [`plots`]: figures (PNG and SVG) of plans and tracked runs.

#![deny(clippy::float_cmp)]

pub mod plots;
