//! An exclusive lock on a folder, so that two runs never write into one folder at once.

use std::fs::{File, OpenOptions};
use std::io;
use std::path::{Path, PathBuf};

/// The lock file a [`FolderLock`] holds inside its folder.
pub const LOCK_FILE: &str = ".sonarq.lock";

/// An exclusive advisory lock on a folder (an OS file lock on `<folder>/.sonarq.lock`), released
/// when dropped, and by the OS when the process dies, however it dies.
#[derive(Debug)]
pub struct FolderLock {
    path: PathBuf,
    _file: File,
}

impl FolderLock {
    /// Takes the lock without waiting; `WouldBlock` if another process (or another lock in this
    /// one) holds it.
    pub fn acquire(folder: &Path) -> io::Result<Self> {
        let path = folder.join(LOCK_FILE);
        let file = OpenOptions::new().create(true).truncate(false).write(true).open(&path)?;
        match file.try_lock() {
            Ok(()) => Ok(Self { path, _file: file }),
            Err(std::fs::TryLockError::WouldBlock) => Err(io::Error::new(
                io::ErrorKind::WouldBlock,
                "is in use by another sonarq run (its lock file is held)",
            )),
            Err(std::fs::TryLockError::Error(e)) => Err(e),
        }
    }

    /// The lock file's path.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_lock_on_the_same_folder_fails_at_once_until_the_first_is_dropped() {
        let dir = tempfile::tempdir().unwrap();
        let first = FolderLock::acquire(dir.path()).unwrap();
        let err = FolderLock::acquire(dir.path()).unwrap_err();
        assert_eq!(err.kind(), io::ErrorKind::WouldBlock);
        assert!(err.to_string().contains("another sonarq run"), "{err}");
        assert!(first.path().ends_with(LOCK_FILE));
        drop(first);
        // Another test of this binary may be spawning `mkfifo` right now: between its fork and
        // its exec the child holds a copy of every descriptor, our lock's included, so the lock
        // can stay taken for that instant. Wait it out (bounded), then it must be free.
        let mut again = FolderLock::acquire(dir.path());
        for _ in 0..200 {
            if again.is_ok() {
                break;
            }
            std::thread::sleep(std::time::Duration::from_millis(10));
            again = FolderLock::acquire(dir.path());
        }
        again.expect("free again");
    }
}
