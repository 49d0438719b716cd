//! The subsume runtime: one 2D simulator of the OBELIX world, shared by every architecture.
//!
//! [`world`] reads floor maps, [`body`] a robot's geometry from its profile, [`simulator`]
//! steps the dynamic state ([`motion`] and [`sensors`] do the geometry, [`coverage`] the area
//! grid, [`spatial_index`] the broad phase), [`environment`] wraps it for outside use.

pub mod agent;
pub mod arbitration;
pub mod body;
pub mod codec;
pub mod coverage;
pub mod environment;
pub mod geometry;
pub mod learner;
pub mod measures;
pub mod motion;
pub mod predicate;
pub mod protocol;
pub mod sensors;
pub mod simulator;
pub mod spatial_index;
pub mod table;
pub mod tables_file;
pub mod trace;
pub mod world;
