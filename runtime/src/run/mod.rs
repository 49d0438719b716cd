//! Running a plan: [`predicate`] evaluates compiled tests, [`arbitration`] picks the behavior
//! in control (subsumption or FSM), [`agent`] decides and observes, [`experiment`] is the front
//! door (setup, checking and seeding), [`trial`] the trial loop, [`report`] and [`measures`] what
//! a run gives, [`tables_file`] learned tables on disk, [`trace`] what a run did move by move,
//! [`reward`] a behavior's reward rules.

pub mod agent;
pub mod arbitration;
pub mod experiment;
mod file_overrides;
pub mod measure_info;
pub mod measures;
pub mod predicate;
pub mod report;
pub mod reward;
pub mod tables_file;
pub mod trace;
pub mod trial;

pub use experiment::{Experiment, Protocol, TablesText, UnsignedTables};
