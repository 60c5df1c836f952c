//! The run folder: created or checked, locked for the whole run, never mixed with another run.
//!
//! - A folder that holds anything but a lock file is refused unless `overwrite` is set; then the
//!   files an earlier run wrote ([`files::is_output`], `run.mcap` and robots' checkpoints
//!   included) are removed first, so nothing of the old run survives beside the new one.
//! - While a run writes, it holds an exclusive lock on the folder ([`sonarq_io::FolderLock`]): a
//!   second run on the same folder fails at once with a clear error, and the OS releases the lock
//!   however the first run ends.
//! - The default folder `runs/<world>-<seed>-<UTC time>` gets a `-2`, `-3`, ... suffix when that
//!   name is taken, and is created atomically, so two runs started in the same second never
//!   share it.

use std::path::{Path, PathBuf};

use sonarq_io::{FolderLock, LOCK_FILE};

use crate::error::{Error, Result};
use crate::outputs::files;

/// A locked run folder; the lock is released when this is dropped.
#[derive(Debug)]
pub struct RunDir {
    path: PathBuf,
    _lock: FolderLock,
}

impl RunDir {
    /// Creates `dir` (and its parents) if needed, takes its lock, and refuses it if it holds
    /// anything but the lock file, unless `overwrite`, which first removes what an earlier run
    /// wrote. A folder holding files no run writes is refused even with `overwrite`.
    pub fn prepare(dir: &Path, overwrite: bool) -> Result<Self> {
        let io = |source| Error::Io { path: dir.to_owned(), source };
        std::fs::create_dir_all(dir).map_err(io)?;
        let lock = FolderLock::acquire(dir).map_err(io)?;
        let mut outputs = Vec::new();
        let mut others = Vec::new();
        for entry in std::fs::read_dir(dir).map_err(io)? {
            let entry = entry.map_err(io)?;
            let name = entry.file_name().to_string_lossy().into_owned();
            if name == LOCK_FILE {
                continue;
            }
            // Only a regular file of an output's name is a run's; a FIFO or a folder named
            // summary.json is the user's and is never removed.
            let regular = entry.file_type().is_ok_and(|t| t.is_file());
            if regular && files::is_output(&name) {
                outputs.push(name);
            } else {
                others.push(name);
            }
        }
        outputs.sort();
        others.sort();
        if !others.is_empty() {
            return Err(Error::OutDirInUse {
                path: dir.to_owned(),
                found: others.join(", "),
                hint: "it holds files no sonarq run writes: choose another folder",
            });
        }
        if !outputs.is_empty() {
            if !overwrite {
                return Err(Error::OutDirInUse {
                    path: dir.to_owned(),
                    found: outputs.join(", "),
                    hint: "an earlier run's files: pass --overwrite (Python: overwrite=True) to replace them, or choose another folder",
                });
            }
            for name in &outputs {
                let path = dir.join(name);
                std::fs::remove_file(&path).map_err(|source| Error::Io { path, source })?;
            }
        }
        let probe = dir.join(".sonarq-write-test");
        std::fs::write(&probe, b"").map_err(io)?;
        std::fs::remove_file(&probe).map_err(|source| Error::Io { path: probe, source })?;
        Ok(Self { path: dir.to_owned(), _lock: lock })
    }

    /// Creates and locks a fresh folder `<base>`, or `<base>-2`, `<base>-3`, ... if taken.
    pub fn fresh(base: &Path) -> Result<Self> {
        if let Some(parent) = base.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent)
                .map_err(|source| Error::Io { path: parent.to_owned(), source })?;
        }
        for n in 1..=10_000u32 {
            let candidate =
                if n == 1 { base.to_owned() } else { PathBuf::from(format!("{}-{n}", base.display())) };
            match std::fs::create_dir(&candidate) {
                Ok(()) => return Self::prepare(&candidate, false),
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {}
                Err(source) => return Err(Error::Io { path: candidate, source }),
            }
        }
        Err(Error::Io { path: base.to_owned(), source: std::io::ErrorKind::AlreadyExists.into() })
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// `runs/<stem>-<seed>-<YYYYMMDDTHHMMSSZ>`: the default run folder's base name.
pub fn default_out_base(stem: &str, seed: u64) -> PathBuf {
    let time: String = humantime::format_rfc3339_seconds(std::time::SystemTime::now())
        .to_string()
        .chars()
        .filter(char::is_ascii_alphanumeric)
        .collect();
    PathBuf::from("runs").join(format!("{stem}-{seed}-{time}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_earlier_runs_files_are_refused_then_replaced_with_overwrite() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("run");
        drop(RunDir::prepare(&out, false).expect("a new folder"));
        std::fs::write(out.join(files::SUMMARY), "{}").unwrap();
        std::fs::write(out.join(files::MCAP), "old").unwrap();
        let msg = RunDir::prepare(&out, false).unwrap_err().to_string();
        assert!(msg.contains("run.mcap, summary.json") && msg.contains("--overwrite"), "{msg}");
        drop(RunDir::prepare(&out, true).expect("overwrite"));
        assert!(!out.join(files::MCAP).exists() && !out.join(files::SUMMARY).exists(), "old files removed");
    }

    #[test]
    fn robots_checkpoints_are_a_runs_files_and_look_alikes_the_users() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("run");
        drop(RunDir::prepare(&out, false).expect("a new folder"));
        std::fs::write(out.join(files::robot_agent(2)), "{}").unwrap();
        let msg = RunDir::prepare(&out, false).unwrap_err().to_string();
        assert!(msg.contains("agent_robot_2.json") && msg.contains("--overwrite"), "{msg}");
        drop(RunDir::prepare(&out, true).expect("overwrite"));
        assert!(!out.join(files::robot_agent(2)).exists(), "an earlier run's robot checkpoint is removed");
        for mine in
            ["agent_robot_0.json", "agent_robot_.json", "agent_robot_x1.json", "agent_robot_1.json.bak"]
        {
            assert!(!files::is_output(mine), "{mine} is not a run's");
        }
    }

    #[test]
    fn foreign_files_are_refused_even_with_overwrite() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("thesis.tex"), "mine").unwrap();
        let msg = RunDir::prepare(dir.path(), true).unwrap_err().to_string();
        assert!(msg.contains("thesis.tex"), "{msg}");
        assert!(dir.path().join("thesis.tex").exists(), "nothing of the user's is removed");
    }

    #[test]
    fn a_locked_folder_is_refused_at_once() {
        let dir = tempfile::tempdir().unwrap();
        let first = RunDir::prepare(dir.path(), false).unwrap();
        let msg = RunDir::prepare(dir.path(), true).unwrap_err().to_string();
        assert!(msg.contains("another sonarq run"), "{msg}");
        drop(first);
        RunDir::prepare(dir.path(), false).expect("free once the first run ends");
    }

    #[test]
    fn fresh_folders_never_collide() {
        let dir = tempfile::tempdir().unwrap();
        let base = dir.path().join("runs").join("corridor-0-20261219T000000Z");
        let a = RunDir::fresh(&base).unwrap();
        let b = RunDir::fresh(&base).unwrap();
        assert_eq!(a.path(), base);
        assert_eq!(b.path(), PathBuf::from(format!("{}-2", base.display())));
    }
}
