//! Integration tests of the tracker against test plants (no rapier): an RK4 integration of
//! the model (optionally mismatched or disturbed) and a scripted plant.

// a failing unwrap is a failing test
#![allow(clippy::unwrap_used)]

mod errors;
mod flight;
mod gain_study;
mod metrics;
mod noise;
mod open_loop;
mod pd;
mod plants;
