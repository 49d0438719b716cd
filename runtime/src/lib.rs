//! The subsume runtime: everything that runs a compiled plan. Three rooms, each with one job,
//! and one front door:
//!
//! - [`sim`]: the one 2D simulator of the OBELIX world. Worlds, the robot's body, sonar and
//!   bump sensing, motion and box pushing, coverage, traces. It knows geometry and nothing of
//!   learning or of the language's plans.
//! - [`learn`]: the learners. Percept bits to table keys ([`learn::codec`]), Q tables,
//!   Q-learning with spread and percolation, [MC91]'s statistical clustering. They see percept
//!   bits, actions and rewards, never geometry.
//! - [`run`]: a plan running in a world. Predicates and arbitration (subsumption, FSM), the
//!   agent that decides and observes, the trial loop, measures and reports, table files.
//!
//! The front door is [`run::Experiment`]: built once from a compiled architecture, a world,
//! overrides and tables to load, it checks everything and then runs any seed. Every command
//! of the `subsume` binary sets up its runs through it.

pub mod learn;
pub mod run;
pub mod sim;
