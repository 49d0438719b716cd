//! `subsume`: compile and run behavior-based robot architectures that learn.

fn main() -> std::process::ExitCode {
    subsume::cli::main()
}
