//! `subsume`: compile and run behavior-based robot architectures that learn.

fn main() -> std::process::ExitCode {
    ignore_file_size_signal();
    subsume::cli::main()
}

/// A write past a file-size limit (`ulimit -f`) raises SIGXFSZ, which by default kills the
/// process on the spot, leaving a temporary file behind and no word. Ignored, the write fails
/// with EFBIG instead, which every output reports as an ordinary error. The process's own
/// policy, so the binary sets it, not the libraries.
fn ignore_file_size_signal() {
    #[cfg(unix)]
    // SAFETY: setting a signal's disposition to "ignore" before any thread starts touches no
    // memory of the program and installs no handler.
    unsafe {
        libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
    }
}
