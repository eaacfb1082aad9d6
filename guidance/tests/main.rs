//! The replanning loop in the simulation: what it must do when replans fail, its
//! determinism, and its arrival in a disturbed sea.

mod common;
mod disturbed;
mod failures;
