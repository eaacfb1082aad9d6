//! Integration tests of the sim crate (one binary).

#![allow(clippy::unwrap_used)]

mod certify;
mod common;
mod dynamics;
mod geometry;
mod world;
