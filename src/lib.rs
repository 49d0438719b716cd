//! `subsume` as a library: the command-line tool's commands ([`cli`]), and [`api`], the entry
//! points other programs (the Python package) call. The binary is `cli::main`.

pub mod api;
pub mod cli;
mod commands;
mod embedded;
mod html;
mod inputs;
mod markdown;
mod output;
mod pictures;
mod report_text;
mod study;
