//! One module per subcommand.

pub mod check;
pub mod compile;
pub mod render;
pub mod run;
