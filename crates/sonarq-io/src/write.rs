//! Atomic writes that never replace anything but a regular file.

use std::fs::{self, File};
use std::io::{self, Write};
use std::path::{Path, PathBuf};

use crate::describe;

/// Most symlinks followed when resolving a write target (Linux's own limit).
const MAX_SYMLINK_HOPS: usize = 40;

/// The file a write to `path` lands in: `path` itself, or, when `path` is a symlink (to any
/// depth), the file it names (which need not exist yet). Fails if that file exists and is not a
/// regular file.
pub fn resolve_write_target(path: &Path) -> io::Result<PathBuf> {
    let mut target = path.to_path_buf();
    for _ in 0..MAX_SYMLINK_HOPS {
        let meta = match fs::symlink_metadata(&target) {
            Ok(meta) => meta,
            Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(target),
            Err(e) => return Err(e),
        };
        let file_type = meta.file_type();
        if file_type.is_symlink() {
            let link = fs::read_link(&target)?;
            target = match target.parent() {
                Some(dir) if link.is_relative() => dir.join(link),
                _ => link,
            };
        } else if file_type.is_file() {
            return Ok(target);
        } else {
            let what = if target == path {
                format!("is {}, not a regular file: refusing to replace it", describe(file_type))
            } else {
                format!(
                    "is a symlink to {}, which is {}, not a regular file: refusing to replace it",
                    target.display(),
                    describe(file_type)
                )
            };
            return Err(io::Error::new(io::ErrorKind::InvalidInput, what));
        }
    }
    Err(io::Error::new(
        io::ErrorKind::InvalidInput,
        format!("has more than {MAX_SYMLINK_HOPS} levels of symlinks"),
    ))
}

/// Writes `bytes` to `path` atomically: a temp file beside the target, fsync, rename, fsync of
/// the folder. A reader sees the old file or the new one, never a torn write; a crash leaves at
/// most a stray `.<name>.tmp-<pid>` file.
///
/// - An existing regular file is replaced (its permissions kept).
/// - A symlink is written *through*: the file it names is replaced (or created) and the link
///   stays a link.
/// - Anything else at the target (a directory, device, FIFO or socket, directly or behind a
///   symlink) is an `InvalidInput` error, and nothing is written.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let target = resolve_write_target(path)?;
    let dir = match target.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = target
        .file_name()
        .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "path has no file name"))?;
    let tmp = dir.join(format!(".{}.tmp-{}", name.to_string_lossy(), std::process::id()));
    let permissions = fs::metadata(&target).ok().map(|m| m.permissions());
    let result = (|| {
        let mut file = File::create(&tmp)?;
        file.write_all(bytes)?;
        if let Some(permissions) = permissions {
            file.set_permissions(permissions)?;
        }
        file.sync_all()?;
        fs::rename(&tmp, &target)?;
        // Persist the rename itself; not every platform can open a folder, so this is best effort.
        if let Ok(d) = File::open(&dir) {
            d.sync_all().ok();
        }
        Ok(())
    })();
    if result.is_err() {
        fs::remove_file(&tmp).ok();
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replaces_the_file_and_leaves_no_temp() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.json");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"two");
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1, "no temp file left behind");
    }

    #[test]
    fn a_missing_folder_is_an_error_and_nothing_is_left() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("missing").join("a.json");
        assert!(write_atomic(&p, b"x").is_err());
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    #[test]
    fn a_directory_at_the_target_is_refused_and_kept() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("out.json");
        fs::create_dir(&p).unwrap();
        let err = write_atomic(&p, b"x").unwrap_err();
        assert_eq!(err.kind(), io::ErrorKind::InvalidInput);
        assert!(err.to_string().contains("a directory"), "{err}");
        assert!(p.is_dir(), "the directory is still there");
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1, "no temp file left behind");
    }

    #[cfg(unix)]
    #[test]
    fn devices_fifos_and_sockets_are_refused() {
        use std::os::unix::fs::FileTypeExt;
        let dir = tempfile::tempdir().unwrap();
        let err = write_atomic(Path::new("/dev/null"), b"x").unwrap_err().to_string();
        assert!(err.contains("character device"), "{err}");
        assert!(fs::metadata("/dev/null").unwrap().file_type().is_char_device(), "untouched");
        let fifo = dir.path().join("pipe");
        assert!(std::process::Command::new("mkfifo").arg(&fifo).status().unwrap().success());
        let err = write_atomic(&fifo, b"x").unwrap_err().to_string();
        assert!(err.contains("a FIFO"), "{err}");
        assert!(fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo(), "the FIFO is kept");
        let sock_path = dir.path().join("sock");
        let _listener = std::os::unix::net::UnixListener::bind(&sock_path).unwrap();
        let err = write_atomic(&sock_path, b"x").unwrap_err().to_string();
        assert!(err.contains("a socket"), "{err}");
    }

    #[cfg(unix)]
    #[test]
    fn a_symlink_is_written_through_and_stays_a_link() {
        let dir = tempfile::tempdir().unwrap();
        let real = dir.path().join("real.json");
        fs::write(&real, b"old").unwrap();
        let link = dir.path().join("link.json");
        std::os::unix::fs::symlink("real.json", &link).unwrap();
        write_atomic(&link, b"new").unwrap();
        assert!(fs::symlink_metadata(&link).unwrap().file_type().is_symlink(), "still a link");
        assert_eq!(fs::read(&real).unwrap(), b"new", "the named file got the bytes");
        // A dangling link creates the file it names.
        let dangling = dir.path().join("dangling.json");
        std::os::unix::fs::symlink("created.json", &dangling).unwrap();
        write_atomic(&dangling, b"made").unwrap();
        assert_eq!(fs::read(dir.path().join("created.json")).unwrap(), b"made");
        // A link to a device is refused, naming both.
        let to_dev = dir.path().join("dev.json");
        std::os::unix::fs::symlink("/dev/null", &to_dev).unwrap();
        let err = write_atomic(&to_dev, b"x").unwrap_err().to_string();
        assert!(err.contains("symlink to /dev/null") && err.contains("character device"), "{err}");
        // A loop of links is an error, not a hang.
        let a = dir.path().join("a");
        let b = dir.path().join("b");
        std::os::unix::fs::symlink("b", &a).unwrap();
        std::os::unix::fs::symlink("a", &b).unwrap();
        assert!(write_atomic(&a, b"x").unwrap_err().to_string().contains("levels of symlinks"));
    }

    #[cfg(unix)]
    #[test]
    fn permissions_of_the_replaced_file_are_kept() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.json");
        fs::write(&p, b"x").unwrap();
        fs::set_permissions(&p, fs::Permissions::from_mode(0o600)).unwrap();
        write_atomic(&p, b"y").unwrap();
        assert_eq!(fs::metadata(&p).unwrap().permissions().mode() & 0o777, 0o600);
    }
}
