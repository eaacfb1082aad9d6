//! Integration tests of the sim crate (one binary).

#![allow(clippy::unwrap_used)]

mod common;
mod dynamics;
