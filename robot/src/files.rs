//! Every input file is read through here: it must be a regular file (a FIFO would block the
//! reader forever, a device such as `/dev/zero` would be read until memory runs out, a
//! directory is no file), and no larger than a bound for its kind, checked before it is read
//! and again while reading (a file that grows). Does not: parse anything.

use std::io::Read;
use std::path::Path;

/// The largest text input (URDF, SRDF, settings, scenario) [bytes].
pub const TEXT_LIMIT: u64 = 64 << 20;

/// The largest mesh file [bytes].
pub const MESH_LIMIT: u64 = 1 << 30;

/// Why a file was not read.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// Not a regular file.
    #[error("is {0}, not a regular file")]
    NotAFile(&'static str),
    /// Larger than its bound.
    #[error("is larger than {limit} bytes ({what}), which no such file needs")]
    TooLarge {
        /// The bound [bytes].
        limit: u64,
        /// How large it is, or that it kept growing.
        what: String,
    },
    /// A symbolic link to nothing (the OS says only "No such file or directory").
    #[error("is a symbolic link to {0}, which does not exist")]
    DanglingLink(String),
    /// What the operating system said (transparent: its words once, not twice in a chain).
    #[error(transparent)]
    Io(#[from] std::io::Error),
}

impl ReadError {
    /// Whether the file is not there (nothing at the path, or a link to nothing): what a
    /// caller reports as a missing file (Python's `FileNotFoundError`).
    pub fn is_not_found(&self) -> bool {
        match self {
            Self::Io(e) => e.kind() == std::io::ErrorKind::NotFound,
            Self::DanglingLink(_) => true,
            _ => false,
        }
    }

    /// The error as the operating system's kind, for callers that keep `std::io::Error`.
    pub fn into_io(self) -> std::io::Error {
        match self {
            Self::Io(e) => e,
            Self::DanglingLink(_) => std::io::Error::new(std::io::ErrorKind::NotFound, self.to_string()),
            other => std::io::Error::new(std::io::ErrorKind::InvalidInput, other.to_string()),
        }
    }
}

/// What kind of thing `meta` describes, in words.
fn kind(meta: &std::fs::Metadata) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let t = meta.file_type();
        if t.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if t.is_char_device() || t.is_block_device() {
            return "a device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if meta.is_dir() { "a directory" } else { "not a file" }
}

/// The bytes of the regular file at `path` (symbolic links followed), at most `limit` of them.
///
/// # Errors
/// [`ReadError::NotAFile`] for a FIFO, device, socket or directory (told apart without opening
/// it, which would block on a FIFO); [`ReadError::TooLarge`]; the operating system's error (a
/// missing file, a loop of links).
pub fn read_bounded(path: &Path, limit: u64) -> Result<Vec<u8>, ReadError> {
    let meta = match std::fs::metadata(path) {
        Ok(meta) => meta,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(match std::fs::read_link(path) {
                Ok(target) => ReadError::DanglingLink(target.display().to_string()),
                Err(_) => ReadError::Io(e),
            });
        }
        Err(e) => return Err(e.into()),
    };
    if !meta.is_file() {
        return Err(ReadError::NotAFile(kind(&meta)));
    }
    if meta.len() > limit {
        return Err(ReadError::TooLarge { limit, what: format!("{} bytes", meta.len()) });
    }
    let mut bytes = Vec::new();
    std::fs::File::open(path)?.take(limit + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(ReadError::TooLarge { limit, what: "it grew while it was read".into() });
    }
    Ok(bytes)
}

/// [`read_bounded`] as UTF-8 text.
///
/// # Errors
/// Those of [`read_bounded`], and text that is not UTF-8.
pub fn read_text(path: &Path, limit: u64) -> Result<String, ReadError> {
    String::from_utf8(read_bounded(path, limit)?).map_err(|e| {
        // Where: a byte that is not UTF-8 names its line (the decoder's offset alone did not).
        let at = e.utf8_error().valid_up_to();
        let line = e.as_bytes()[..at].iter().filter(|b| **b == b'\n').count() + 1;
        let what =
            format!("is not UTF-8 text: line {line}, byte {} of the file ({})", at + 1, e.utf8_error());
        ReadError::Io(std::io::Error::new(std::io::ErrorKind::InvalidData, what))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fifos_devices_directories_and_large_files_are_refused_without_blocking() {
        let dir = std::env::temp_dir().join(format!("planner-files-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let small = dir.join("small.txt");
        std::fs::write(&small, "hello").unwrap();
        assert_eq!(read_text(&small, 100).unwrap(), "hello");
        assert!(matches!(read_bounded(&small, 3), Err(ReadError::TooLarge { .. })));
        assert!(matches!(read_bounded(&dir, 100), Err(ReadError::NotAFile("a directory"))));
        #[cfg(unix)]
        {
            let fifo = dir.join("pipe");
            let _ = std::fs::remove_file(&fifo);
            assert!(std::process::Command::new("mkfifo").arg(&fifo).status().unwrap().success());
            let e = read_bounded(&fifo, 100).unwrap_err().to_string();
            assert!(e.contains("FIFO"), "{e}");
            let e = read_bounded(Path::new("/dev/zero"), 100).unwrap_err().to_string();
            assert!(e.contains("device"), "{e}");
            let link = dir.join("zero.stl");
            let _ = std::fs::remove_file(&link);
            std::os::unix::fs::symlink("/dev/zero", &link).unwrap();
            assert!(read_bounded(&link, 100).unwrap_err().to_string().contains("device"));
            // A link to nothing says so, once (the OS error was printed twice in a chain).
            let dangling = dir.join("gone.toml");
            let _ = std::fs::remove_file(&dangling);
            std::os::unix::fs::symlink(dir.join("nowhere.toml"), &dangling).unwrap();
            let e = read_bounded(&dangling, 100).unwrap_err();
            assert!(
                e.to_string().starts_with("is a symbolic link to ")
                    && e.to_string().ends_with("nowhere.toml, which does not exist"),
                "{e}"
            );
            assert!(std::error::Error::source(&e).is_none());
            let missing = read_bounded(&dir.join("missing"), 100).unwrap_err();
            assert!(std::error::Error::source(&missing).is_none(), "{missing:?}");
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
}
