//! `auv campaign`: Monte Carlo campaigns over random fields and disturbances.
//!
//! A [`spec::Spec`] (a TOML file) says how cases are drawn ([`crate::fields::FieldSpec`],
//! [`spec::Disturbances`]), planned and flown. Every case is reproducible from (master seed,
//! case index) alone ([`case::draw`]) and can be written out as an ordinary scenario file
//! ([`case::export`]). [`run`] runs cases in parallel into a campaign directory, one file
//! per finished case, so a killed campaign resumes where it stopped and the shards of a
//! cluster run ([`run::Shard`]) are merged by copying files ([`report::merge`]);
//! [`report`] makes `cases.csv`, `campaign.md` and the figures from those files alone.

pub mod case;
pub mod report;
pub mod rows;
pub mod run;
pub mod spec;

pub use case::{Case, draw, export};
pub use run::Shard;
pub use spec::Spec;
