//! One module per subcommand.

pub mod ab;
pub mod check;
pub mod compile;
pub mod measures;
pub mod merge;
pub mod render;
pub mod reproduce;
pub mod run;
pub mod studies;
pub mod study;
