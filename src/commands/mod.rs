//! One module per subcommand.

pub mod ab;
pub mod check;
pub mod compile;
pub mod completions;
pub mod explain;
pub mod fmt;
pub mod list;
pub mod measures;
pub mod merge;
pub mod new;
pub mod render;
pub mod replay;
pub mod reproduce;
pub mod robot;
pub mod run;
pub mod studies;
pub mod study;

/// The documented limits of counts given on the command line (README, "Limits"). Each is far
/// above any study of these papers and low enough that memory and thread start-up stay small.
pub mod limits {
    pub const SEEDS: usize = 100_000;
    pub const JOBS: usize = 256;
    pub const TRIALS: u32 = subsume_runtime::run::experiment::MAX_TRIALS;
    pub const STEPS: u32 = subsume_runtime::run::experiment::MAX_STEPS;

    fn within<T: std::str::FromStr + PartialOrd + std::fmt::Display + Copy>(
        text: &str,
        low: T,
        high: T,
    ) -> Result<T, String> {
        let value: T = text.trim().parse().map_err(|_| format!("`{text}` is not a whole number"))?;
        if value < low || value > high {
            return Err(format!("must be from {low} to {high}"));
        }
        Ok(value)
    }

    pub fn seeds(text: &str) -> Result<usize, String> {
        within(text, 1, SEEDS)
    }

    pub fn jobs(text: &str) -> Result<usize, String> {
        within(text, 1, JOBS)
    }

    pub fn trials(text: &str) -> Result<u32, String> {
        within(text, 1, TRIALS)
    }

    pub fn steps(text: &str) -> Result<u32, String> {
        within(text, 1, STEPS)
    }
}
