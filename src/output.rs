//! Writing the user's files safely: atomically (a temporary file renamed into place), and
//! never over an existing file unless the user said `--force`.

use std::io::Write;
use std::path::Path;

/// Writes `bytes` to `path`. Without `force`, an existing file is left untouched and reported.
pub fn write_file(path: &Path, bytes: &[u8], force: bool) -> Result<(), String> {
    write_file_with(path, force, |file| file.write_all(bytes))
}

/// Writes to `path` what `write` writes, as [`write_file`] writes bytes (atomically, and not
/// over an existing file without `force`), for an output too large to hold in memory first: a
/// report that lists every seed of a 10,000-seed study.
pub fn write_file_with(
    path: &Path,
    force: bool,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), String> {
    if !force && path.exists() {
        return Err(format!("{} already exists; pass --force to overwrite it", path.display()));
    }
    let directory = path.parent().filter(|parent| !parent.as_os_str().is_empty()).unwrap_or(Path::new("."));
    std::fs::create_dir_all(directory).map_err(|error| format!("cannot create {}: {error}", directory.display()))?;
    // A fresh name with a random part, created exclusively (`O_EXCL`), so that no planted file
    // or symbolic link can be written through; removed again if anything below fails.
    let name = path.file_name().map(|name| name.to_string_lossy().to_string()).unwrap_or_default();
    let temporary = tempfile::Builder::new()
        .prefix(&format!(".{name}."))
        .suffix(".tmp")
        .tempfile_in(directory)
        .map_err(|error| format!("cannot write {}: {error}", path.display()))?;
    let written = (|| -> std::io::Result<tempfile::NamedTempFile> {
        let mut file = std::io::BufWriter::new(temporary);
        write(&mut file)?;
        let file = file.into_inner().map_err(std::io::IntoInnerError::into_error)?;
        file.as_file().sync_all()?;
        Ok(file)
    })();
    let temporary = written.map_err(|error| format!("cannot write {}: {error}", path.display()))?;
    let placed = if force {
        // Renaming replaces a link at `path` itself, never the file it points to.
        temporary.persist(path)
    } else {
        // A hard link fails if the target appeared meanwhile, so a racing writer is not clobbered.
        temporary.persist_noclobber(path)
    };
    placed.map(drop).map_err(|error| format!("cannot write {}: {}", path.display(), error.error))
}

/// Prints to standard output. A closed pipe (`subsume ... | head`) ends the output quietly,
/// as ripgrep and fd do; any other failure, such as a full disk, is an error.
pub fn print_stdout(text: &str) -> Result<(), String> {
    let mut stdout = std::io::stdout().lock();
    match stdout.write_all(text.as_bytes()).and_then(|()| stdout.flush()) {
        Ok(()) => Ok(()),
        Err(error) if error.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(error) => Err(format!("cannot write to standard output: {error}")),
    }
}

/// Prints to standard error, for messages. If standard error itself is closed there is no one
/// left to tell, so a failure is ignored rather than turned into a crash.
pub fn print_stderr(text: &str) {
    let mut stderr = std::io::stderr().lock();
    let _ = stderr.write_all(text.as_bytes()).and_then(|()| stderr.flush());
}

/// `eprintln!` that never panics: see [`print_stderr`].
#[macro_export]
macro_rules! say {
    ($($argument:tt)*) => {
        $crate::output::print_stderr(&format!("{}\n", format_args!($($argument)*)))
    };
}

/// Checks, before a long run starts, that every output can be written: no two outputs name one
/// file, none exists unless `force` (a dangling symbolic link counts as existing), and each
/// one's folder can take a new file. `outputs` pairs each path with the flag that named it.
pub fn check_destinations(outputs: &[(&str, &Path)], force: bool) -> Result<(), String> {
    for (index, (flag, path)) in outputs.iter().enumerate() {
        if let Some((other, _)) = outputs[..index].iter().find(|(_, earlier)| earlier == path) {
            return Err(format!("{other} and {flag} both name {}; give each its own file", path.display()));
        }
        if let Ok(metadata) = std::fs::symlink_metadata(path) {
            if metadata.file_type().is_symlink() && std::fs::metadata(path).is_err() {
                return Err(format!(
                    "{flag} {} is a dangling symbolic link; remove it or choose another path",
                    path.display()
                ));
            }
            if metadata.is_dir() {
                return Err(format!("{flag} {} is a folder; name a file", path.display()));
            }
            if !force {
                return Err(format!("{} already exists; pass --force to overwrite it", path.display()));
            }
        }
        let directory = path.parent().filter(|parent| !parent.as_os_str().is_empty()).unwrap_or(Path::new("."));
        std::fs::create_dir_all(directory)
            .map_err(|error| format!("{flag}: cannot create {}: {error}", directory.display()))?;
        // A probe made as the temporaries are (random name, exclusive), and removed on drop.
        tempfile::Builder::new()
            .prefix(".subsume-probe.")
            .tempfile_in(directory)
            .map_err(|error| format!("{flag}: cannot write into {}: {error}", directory.display()))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A writer that fails part way leaves neither the file nor its temporary behind, and an
    /// existing file is kept without `force`.
    #[test]
    fn a_failed_or_refused_write_leaves_nothing_behind() {
        let folder = tempfile::tempdir().unwrap();
        let path = folder.path().join("out.csv");
        let failed = write_file_with(&path, false, |file| {
            file.write_all(b"half a row")?;
            Err(std::io::Error::other("disk full"))
        });
        assert!(failed.unwrap_err().contains("disk full"));
        assert_eq!(std::fs::read_dir(folder.path()).unwrap().count(), 0);
        write_file_with(&path, false, |file| file.write_all(b"first")).unwrap();
        assert!(write_file_with(&path, false, |file| file.write_all(b"second")).unwrap_err().contains("--force"));
        assert_eq!(std::fs::read(&path).unwrap(), b"first");
        write_file_with(&path, true, |file| file.write_all(b"second")).unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"second");
        assert_eq!(std::fs::read_dir(folder.path()).unwrap().count(), 1);
    }

    /// A link planted where a predictable temporary name would be (the old `.NAME.PID.tmp`)
    /// is never written through: temporaries get a random name and are created exclusively.
    #[cfg(unix)]
    #[test]
    fn a_planted_link_does_not_catch_the_write() {
        let folder = tempfile::tempdir().unwrap();
        let victim = folder.path().join("victim.txt");
        std::fs::write(&victim, "keep me").unwrap();
        let path = folder.path().join("out.json");
        std::os::unix::fs::symlink(&victim, folder.path().join(format!(".out.json.{}.tmp", std::process::id())))
            .unwrap();
        write_file(&path, b"result", false).unwrap();
        assert_eq!(std::fs::read_to_string(&victim).unwrap(), "keep me");
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "result");
    }
}
