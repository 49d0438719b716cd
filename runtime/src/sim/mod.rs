//! The simulator: [`world`] reads floor maps, [`body`] a robot's geometry from its profile,
//! [`simulator`] steps the dynamic state ([`motion`] and [`sensors`] do the geometry on the
//! closed forms of [`geometry`], sensing its cones four at a time in `cone_lanes`; [`coverage`]
//! keeps the area grid, [`spatial_index`] the broad phase of the statics, [`boxes`] that of
//! the boxes), [`environment`] wraps it for outside code.

pub mod body;
pub mod boxes;
mod cone_lanes;
pub mod coverage;
pub mod environment;
pub mod generate;
pub mod geometry;
pub mod motion;
pub mod seeding;
pub mod sensors;
pub mod simulator;
pub mod spatial_index;
pub mod world;
