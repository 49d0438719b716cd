//! Studies: experiments described as data, run over many seeds in parallel, summarised with
//! confidence intervals beside the published figures, and drawn.
//!
//! [`file`] reads and checks a study before anything runs; [`execute`] runs its seeds;
//! [`collect`] folds them as they finish, their measures into a [`measure_store`];
//! [`stats`] computes intervals and verdicts; [`summary`] aggregates runs into the report
//! data; [`write`] turns that into Markdown, JSON, CSV; [`plots`] draws it.

pub mod collect;
pub mod exact_sum;
pub mod execute;
pub mod file;
pub(crate) mod measure_store;
pub mod plots;
pub mod readings;
pub mod robustness;
pub mod stats;
pub mod summary;
pub mod write;

#[cfg(test)]
mod calibration_tests;
