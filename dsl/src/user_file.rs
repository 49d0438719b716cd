//! Reading a file the user named: only a regular file is read. A named pipe, a device or a
//! socket would block a reader or never end (a FIFO called `robot.arch` stops `check` for
//! good), so each is refused with what it is, before a byte is read.

use std::io::Read;
use std::path::Path;

/// The bytes of `path` (following symbolic links) if it is a regular file.
pub fn read_bytes(path: &Path) -> std::io::Result<Vec<u8>> {
    let mut bytes = Vec::new();
    open_regular(path)?.read_to_end(&mut bytes)?;
    Ok(bytes)
}

/// `path` opened for reading (following symbolic links) if it is a regular file, for a reader
/// that streams a file too large to hold.
pub fn open_regular(path: &Path) -> std::io::Result<std::fs::File> {
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    // Opening a FIFO for reading waits for a writer; non-blocking, the open returns at once and
    // the file's kind is checked on what was opened, so that nothing can be swapped in between.
    #[cfg(unix)]
    std::os::unix::fs::OpenOptionsExt::custom_flags(&mut options, libc::O_NONBLOCK);
    let file = options.open(path)?;
    let kind = file.metadata()?.file_type();
    if !kind.is_file() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!("it is {}, not a regular file", describe_kind(&kind)),
        ));
    }
    Ok(file)
}

/// The text of `path` if it is a regular file of UTF-8.
pub fn read_text(path: &Path) -> std::io::Result<String> {
    String::from_utf8(read_bytes(path)?)
        .map_err(|_| std::io::Error::new(std::io::ErrorKind::InvalidData, "it is not UTF-8 text"))
}

fn describe_kind(kind: &std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if kind.is_fifo() {
            return "a named pipe";
        }
        if kind.is_socket() {
            return "a socket";
        }
        if kind.is_char_device() || kind.is_block_device() {
            return "a device";
        }
    }
    if kind.is_dir() {
        "a folder"
    } else {
        "not a file"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_regular_files_are_read() {
        let folder = tempfile_free_folder();
        let file = folder.join("a.arch");
        std::fs::write(&file, "text").unwrap();
        assert_eq!(read_text(&file).unwrap(), "text");
        let error = read_bytes(&folder).unwrap_err();
        assert!(error.to_string().contains("a folder"), "{error}");
        #[cfg(unix)]
        {
            let fifo = folder.join("pipe.arch");
            let made = std::process::Command::new("mkfifo").arg(&fifo).status();
            if made.is_ok_and(|status| status.success()) {
                let error = read_bytes(&fifo).unwrap_err();
                assert!(error.to_string().contains("a named pipe"), "{error}");
            }
            let error = read_bytes(Path::new("/dev/zero")).unwrap_err();
            assert!(error.to_string().contains("a device"), "{error}");
        }
        std::fs::remove_dir_all(&folder).unwrap();
    }

    fn tempfile_free_folder() -> std::path::PathBuf {
        let folder = std::env::temp_dir().join(format!("subsume-user-file-{}", std::process::id()));
        std::fs::create_dir_all(&folder).unwrap();
        folder
    }
}
