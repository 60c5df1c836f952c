//! Size-capped reads of regular files.

use std::fs::File;
use std::io::{self, Read};
use std::path::Path;

use crate::{describe, format_bytes};

/// Fails unless `path` (after following symlinks) is a regular file.
///
/// Readers call this before opening: opening a FIFO blocks until a writer appears, and a device
/// such as `/dev/zero` never ends.
pub fn regular_file_check(path: &Path) -> io::Result<()> {
    let meta = std::fs::metadata(path)?;
    if meta.is_file() {
        Ok(())
    } else {
        Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("is {}, not a regular file", describe(meta.file_type())),
        ))
    }
}

/// Reads the whole of the regular file at `path`, failing once more than `limit` bytes arrive.
///
/// The limit is enforced on the bytes read (a `take(limit + 1)` reader), not on the file's
/// metadata, so a file that grows while it is read cannot slip past it.
pub fn read_capped(path: &Path, limit: u64) -> io::Result<Vec<u8>> {
    regular_file_check(path)?;
    let file = File::open(path)?;
    let mut bytes = Vec::new();
    file.take(limit.saturating_add(1)).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(io::Error::new(
            io::ErrorKind::FileTooLarge,
            format!("is larger than {} (the limit for this kind of file)", format_bytes(limit)),
        ));
    }
    Ok(bytes)
}

/// [`read_capped`], then UTF-8 decoding; invalid UTF-8 is an `InvalidData` error naming the
/// byte offset.
pub fn read_text_capped(path: &Path, limit: u64) -> io::Result<String> {
    let bytes = read_capped(path, limit)?;
    String::from_utf8(bytes).map_err(|e| {
        io::Error::new(
            io::ErrorKind::InvalidData,
            format!("is not UTF-8 text (invalid byte at offset {})", e.utf8_error().valid_up_to()),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_up_to_the_limit_and_refuses_more() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.txt");
        std::fs::write(&p, b"12345").unwrap();
        assert_eq!(read_capped(&p, 5).unwrap(), b"12345");
        let err = read_capped(&p, 4).unwrap_err();
        assert_eq!(err.kind(), io::ErrorKind::FileTooLarge);
        assert!(err.to_string().contains("4 B"), "{err}");
    }

    #[test]
    fn directories_and_devices_are_refused_by_kind() {
        let dir = tempfile::tempdir().unwrap();
        let err = read_capped(dir.path(), 10).unwrap_err().to_string();
        assert!(err.contains("a directory"), "{err}");
        #[cfg(unix)]
        {
            let err = read_capped(Path::new("/dev/zero"), 10).unwrap_err().to_string();
            assert!(err.contains("character device"), "{err}");
            let link = dir.path().join("zero.toml");
            std::os::unix::fs::symlink("/dev/zero", &link).unwrap();
            let err = read_capped(&link, 10).unwrap_err().to_string();
            assert!(err.contains("character device"), "a symlink to a device: {err}");
        }
    }

    #[cfg(unix)]
    #[test]
    fn a_fifo_is_refused_without_blocking() {
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("pipe.toml");
        let status = std::process::Command::new("mkfifo").arg(&fifo).status().unwrap();
        assert!(status.success());
        let err = read_capped(&fifo, 10).unwrap_err().to_string();
        assert!(err.contains("a FIFO"), "{err}");
    }

    #[test]
    fn text_must_be_utf8() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("b.json");
        std::fs::write(&p, b"ab\xffcd").unwrap();
        let err = read_text_capped(&p, 100).unwrap_err();
        assert_eq!(err.kind(), io::ErrorKind::InvalidData);
        assert!(err.to_string().contains("offset 2"), "{err}");
    }
}
