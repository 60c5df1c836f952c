//! Crash safety (issue 5): a run that dies keeps every chunk it completed, readable without the
//! footer.

pub mod common;

use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::{agent_steps, assert_strictly_increasing_per_topic, read_messages, scene, step};
use sonarq_record::{RecordConfig, Recorder};

const FLUSHED: u64 = 200;
const UNFLUSHED: u64 = 150;

/// Writes `FLUSHED` steps and flushes; returns the recorder and how many messages were flushed.
fn flushed_recorder(path: &std::path::Path, config: &RecordConfig) -> (Recorder, u64) {
    let mut rec = Recorder::create(path, config, &scene()).expect("create");
    for s in 0..FLUSHED {
        rec.record_step(&step(s).record()).expect("step");
    }
    rec.flush().expect("flush");
    let flushed = rec.stats().messages;
    (rec, flushed)
}

#[test]
fn a_snapshot_taken_right_after_flush_reads_every_flushed_message() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("run.mcap");
    let (mut rec, flushed) = flushed_recorder(&path, &RecordConfig::default());
    // What a SIGKILL right now would leave on disk.
    let snapshot = std::fs::read(&path).expect("read");
    assert!(mcap::read::footer(&snapshot).is_err(), "no footer yet");

    let (strict, err) = read_messages(&snapshot, false);
    assert!(err.is_some(), "a strict reader reports the missing end");
    assert_eq!(strict.len() as u64, flushed, "…after yielding every flushed message");

    let (messages, _) = read_messages(&snapshot, true);
    assert_eq!(messages.len() as u64, flushed, "all flushed messages, tolerant reader");
    assert_eq!(agent_steps(&messages), (0..FLUSHED).collect::<Vec<_>>(), "every flushed step, in order");
    assert_strictly_increasing_per_topic(&messages);

    // The recorder carries on and finishes normally afterwards.
    rec.record_step(&step(FLUSHED).record()).expect("step after flush");
    rec.finish().expect("finish");
    let (all, err) = read_messages(&std::fs::read(&path).expect("read"), false);
    assert!(err.is_none(), "{err:?}");
    assert_eq!(agent_steps(&all).len() as u64, FLUSHED + 1, "finished file has everything");
}

#[test]
fn a_recorder_that_never_finishes_leaves_its_completed_chunks_readable() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("run.mcap");
    // Small chunks, so the unflushed tail also completes some chunks on its own.
    let config = RecordConfig { chunk_bytes: 16 * 1024, ..RecordConfig::default() };
    let (mut rec, flushed) = flushed_recorder(&path, &config);
    for s in FLUSHED..FLUSHED + UNFLUSHED {
        rec.record_step(&step(s).record()).expect("step");
    }
    // No finish, no Drop: buffers and the open chunk are lost, as in a SIGKILL.
    std::mem::forget(rec);

    let bytes = std::fs::read(&path).expect("read");
    let (messages, err) = read_messages(&bytes, true);
    assert!(err.is_some(), "the stream ends at the torn chunk with an error, not a panic");
    assert!(
        messages.len() as u64 >= flushed,
        "at least the flushed messages: {} < {flushed}",
        messages.len()
    );
    let steps = agent_steps(&messages);
    assert_eq!(steps[..FLUSHED as usize], (0..FLUSHED).collect::<Vec<_>>()[..], "every flushed step");
    assert!(steps.len() as u64 > FLUSHED, "chunks completed after the flush survive too: {}", steps.len());
    assert_eq!(steps, (0..steps.len() as u64).collect::<Vec<_>>(), "no gaps: whole chunks only");
    assert_strictly_increasing_per_topic(&messages);
}

/// Not a test on its own: the child process of `a_sigkilled_process_leaves_a_readable_file`.
/// Without `SONARQ_RECORD_SIGKILL_CHILD` set it does nothing.
#[test]
fn sigkill_child() {
    let Some(path) = std::env::var_os("SONARQ_RECORD_SIGKILL_CHILD") else { return };
    let (mut rec, flushed) = flushed_recorder(std::path::Path::new(&path), &RecordConfig::default());
    for s in FLUSHED..FLUSHED + UNFLUSHED {
        rec.record_step(&step(s).record()).expect("step");
    }
    println!("FLUSHED {flushed}");
    // Wait to be killed (bounded, in case the parent is gone), then die without finishing.
    std::thread::sleep(Duration::from_secs(30));
    std::process::abort();
}

#[test]
fn a_sigkilled_process_leaves_a_readable_file() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("run.mcap");
    let exe = std::env::current_exe().expect("test binary");
    let mut child = Command::new(exe)
        .args(["--exact", "sigkill_child", "--nocapture", "--test-threads=1"])
        .env("SONARQ_RECORD_SIGKILL_CHILD", &path)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("spawn child");
    let stdout = child.stdout.take().expect("child stdout");
    let start = Instant::now();
    let mut flushed = None;
    for line in BufReader::new(stdout).lines() {
        let line = line.expect("child output");
        // The harness may print "test sigkill_child ... " on the same line first.
        if let Some(at) = line.find("FLUSHED ") {
            flushed = line[at + "FLUSHED ".len()..].trim().parse::<u64>().ok();
            break;
        }
        assert!(start.elapsed() < Duration::from_secs(120), "child too slow");
    }
    child.kill().expect("SIGKILL the child");
    let status = child.wait().expect("reap");
    assert!(!status.success(), "the child was killed, not finished");
    let flushed = flushed.expect("the child reported its flush");

    let bytes = std::fs::read(&path).expect("read");
    assert!(mcap::read::footer(&bytes).is_err(), "killed before the footer");
    let (messages, _) = read_messages(&bytes, true);
    assert!(
        messages.len() as u64 >= flushed,
        "every flushed message survives: {} < {flushed}",
        messages.len()
    );
    let steps = agent_steps(&messages);
    assert_eq!(steps[..FLUSHED as usize], (0..FLUSHED).collect::<Vec<_>>()[..], "every flushed step");
    assert_strictly_increasing_per_topic(&messages);
}
