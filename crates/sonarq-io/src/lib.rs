//! File primitives every sonarq crate shares, so that each rule lives in one place:
//!
//! - [`write_atomic`]: a temp file beside the target, fsync, rename. It refuses a target that
//!   exists and is not a regular file (a directory, device, FIFO or socket is never replaced) and
//!   writes *through* a symlink to the file it names, as `echo > link` would.
//! - [`read_capped`] / [`read_text_capped`]: read at most a limit of bytes through a
//!   `take(limit)` reader (file metadata is not trusted: a device reports length 0), refusing
//!   anything that is not a regular file before opening it (opening a FIFO would block).
//! - [`FolderLock`]: an exclusive, non-blocking lock on a folder, held while a run writes into it.
//!
//! Errors are [`std::io::Error`]s whose message names the problem (kind of file, limit); callers
//! add the path.

mod lock;
mod read;
mod write;

pub use lock::{FolderLock, LOCK_FILE};
pub use read::{read_capped, read_text_capped, regular_file_check};
pub use write::{resolve_write_target, write_atomic};

/// A human-readable size: `512 B`, `64 KiB`, `1.5 MiB`, `2 GiB`.
pub fn format_bytes(n: u64) -> String {
    const UNITS: [&str; 4] = ["KiB", "MiB", "GiB", "TiB"];
    if n < 1024 {
        return format!("{n} B");
    }
    let mut value = n as f64 / 1024.0;
    let mut unit = 0;
    while value >= 1024.0 && unit + 1 < UNITS.len() {
        value /= 1024.0;
        unit += 1;
    }
    if value.fract() == 0.0 {
        format!("{value:.0} {}", UNITS[unit])
    } else {
        format!("{value:.1} {}", UNITS[unit])
    }
}

/// What kind of non-regular file `file_type` is, for error messages.
pub(crate) fn describe(file_type: std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if file_type.is_fifo() {
            return "a FIFO";
        }
        if file_type.is_socket() {
            return "a socket";
        }
        if file_type.is_block_device() {
            return "a block device";
        }
        if file_type.is_char_device() {
            return "a character device";
        }
    }
    if file_type.is_dir() {
        "a directory"
    } else if file_type.is_symlink() {
        "a symbolic link"
    } else if file_type.is_file() {
        "a regular file"
    } else {
        "not a regular file"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_read_well() {
        assert_eq!(format_bytes(0), "0 B");
        assert_eq!(format_bytes(1023), "1023 B");
        assert_eq!(format_bytes(64 * 1024), "64 KiB");
        assert_eq!(format_bytes(3 * 512 * 1024), "1.5 MiB");
        assert_eq!(format_bytes(2 << 30), "2 GiB");
    }
}
