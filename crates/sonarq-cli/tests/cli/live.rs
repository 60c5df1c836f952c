//! `train --live` and `eval --live` end to end with a real WebSocket viewer (sonarq-record's test
//! viewer, written from the Foxglove WebSocket protocol spec): the URL on stderr, every topic of
//! the run's `run.mcap` advertised with its schema, the file's messages; the run's numbers the
//! same as without the view; real time held to 10 steps a second; a taken port named.

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Output, Stdio};
use std::sync::mpsc;
use std::thread::JoinHandle;
use std::time::Duration;

use foxglove::messages::{FrameTransform, LaserScan, SceneUpdate};
use prost::Message as _;

use crate::common::{summary, train};

#[path = "../../../sonarq-record/tests/common/viewer.rs"]
mod viewer;

use viewer::{Viewer, file_channels};

const TIMEOUT: Duration = Duration::from_secs(60);

/// A free port on this machine, as `--live` takes it.
const ANY_PORT: &str = "127.0.0.1:0";

/// `train args --quiet --out out`.
fn quiet_train(args: &[&str], out: &Path) -> Output {
    let out = out.display().to_string();
    train(&[args, &["--quiet", "--out", &out]].concat())
}

/// Starts `exe` with `args`, and a thread that reads its stderr: the live view's URL (from
/// `live view: ws://…`) goes to the receiver, every line to the thread's result.
fn spawn_live(exe: &str, args: &[&str]) -> (Child, mpsc::Receiver<String>, JoinHandle<Vec<String>>) {
    let mut child = Command::new(exe)
        .args(args)
        .stderr(Stdio::piped())
        .stdout(Stdio::null())
        .spawn()
        .expect("the binary starts");
    let stderr = child.stderr.take().expect("piped stderr");
    let (url_tx, url_rx) = mpsc::channel();
    let lines = std::thread::spawn(move || {
        let mut all = Vec::new();
        for line in BufReader::new(stderr).lines().map_while(Result::ok) {
            if let Some(rest) = line.strip_prefix("live view: ") {
                let _ = url_tx.send(rest.split_whitespace().next().unwrap_or_default().to_owned());
            }
            all.push(line);
        }
        all
    });
    (child, url_rx, lines)
}

/// Connects a viewer to the run's URL and reads until the run's end closes the connection;
/// the viewer and the run's stderr.
fn watch_to_the_end(
    mut child: Child,
    url: &mpsc::Receiver<String>,
    lines: JoinHandle<Vec<String>>,
) -> (Viewer, String) {
    let url = url.recv_timeout(TIMEOUT).expect("the live view's URL on stderr");
    assert!(url.starts_with("ws://127.0.0.1:") && !url.ends_with(":0"), "a real port: {url}");
    let mut viewer = Viewer::connect(&url);
    viewer.read_until(TIMEOUT, |v| v.closed);
    let status = child.wait().expect("the run ends");
    let stderr = lines.join().expect("stderr reader").join("\n");
    assert!(status.success(), "{stderr}");
    assert!(stderr.contains("(in Foxglove: Open connection)"), "{stderr}");
    assert!(viewer.closed, "the run's end closes the connection");
    (viewer, stderr)
}

#[test]
fn train_live_serves_every_topic_of_its_run_mcap_and_changes_no_number() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("live");
    // 2 s at 30 steps a second: the viewer connects long before the end.
    let run = ["--steps", "60", "--window", "10", "--record", "every"];
    let out_arg = out.display().to_string();
    let live_args = [&run[..], &["--live", ANY_PORT, "--live-rate", "30", "--out", &out_arg]].concat();
    let (child, url, lines) = spawn_live(env!("CARGO_BIN_EXE_train"), &live_args);
    let (viewer, _) = watch_to_the_end(child, &url, lines);

    let bytes = std::fs::read(out.join("run.mcap")).expect("run.mcap");
    assert_eq!(viewer.channels_by_topic(), file_channels(&bytes), "exactly run.mcap's channels and schemas");
    let scans = viewer.on("/sonar/0");
    assert!(!scans.is_empty(), "scans arrive");
    for r in &scans {
        let scan = LaserScan::decode(r.data.as_slice()).expect("a LaserScan, as the schema says");
        assert_eq!(scan.frame_id, "sonar_0");
    }
    let world = SceneUpdate::decode(viewer.on("/world")[0].data.as_slice()).expect("a SceneUpdate");
    assert!(world.entities.iter().any(|e| !e.cubes.is_empty()), "the corridor's walls");
    let tf: Vec<FrameTransform> = viewer
        .on("/tf")
        .iter()
        .map(|r| FrameTransform::decode(r.data.as_slice()).expect("a transform"))
        .collect();
    assert!(tf.iter().any(|t| t.child_frame_id == "robot"), "the robot's pose");
    assert!(tf.iter().any(|t| t.child_frame_id == "sonar_7"), "the sonar mounts");
    // The same messages as the file (every step recorded there): the scans at the same times.
    let file = mcap::MessageStream::new(&bytes).expect("an MCAP file");
    let file_scans: Vec<(u64, Vec<u8>)> = file
        .map(|m| m.expect("a message"))
        .filter(|m| m.channel.topic == "/sonar/0")
        .map(|m| (m.log_time, m.data.to_vec()))
        .collect();
    for r in scans {
        let same = file_scans.iter().find(|(t, _)| *t == r.log_time).map(|(_, d)| d);
        assert_eq!(same, Some(&r.data), "/sonar/0 at {} ns is the file's message", r.log_time);
    }

    assert_same_run_unwatched(&run, &out, &dir.path().join("plain"));
}

/// Runs `train run` without the live view into `plain`: its `metrics.csv` is the live run's in
/// `live`, bit for bit (watched or not, the run is the same).
fn assert_same_run_unwatched(run: &[&str], live: &Path, plain: &Path) {
    let o = quiet_train(run, plain);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let read = |d: &Path| std::fs::read_to_string(d.join("metrics.csv")).expect("metrics.csv");
    assert_eq!(read(live), read(plain), "the live view changes no number");
}

#[test]
fn eval_live_serves_the_scene_and_scans() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("eval").display().to_string();
    // 2 s at 100 steps a second (every 4th shown).
    let args = ["--untrained", "--live", ANY_PORT, "--live-rate", "100", "--steps", "200", "--out", &out];
    let (child, url, lines) = spawn_live(env!("CARGO_BIN_EXE_eval"), &args);
    let (viewer, _) = watch_to_the_end(child, &url, lines);
    assert!(!viewer.on("/world").is_empty(), "the scene, latched for a viewer that came late");
    assert!(!viewer.on("/sonar/3").is_empty(), "scans of the steps shown");
}

#[test]
fn live_real_time_runs_at_most_ten_steps_a_second() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("run");
    let o = quiet_train(&["--live", ANY_PORT, "--steps", "21", "--record", "off"], &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(o.stderr.is_empty(), "--quiet hides the URL too: {}", String::from_utf8_lossy(&o.stderr));
    // 21 steps are 20 periods of 100 ms after the first: at least 2 s. Only the pacing is
    // checked tightly; the lower bound is loose (the machine is shared).
    let wall_s = summary(&out)["wall_time_s"].as_f64().expect("wall_time_s");
    let rate = 20.0 / wall_s;
    assert!((1.0..=10.2).contains(&rate), "{rate:.2} steps/s over {wall_s:.2} s, want about 10");
}

#[test]
fn live_max_does_not_pace_the_run_nor_change_it() {
    let dir = tempfile::tempdir().expect("tempdir");
    let (live, plain) = (dir.path().join("live"), dir.path().join("plain"));
    let run = ["--steps", "2000", "--window", "500", "--record", "off"];
    let o = quiet_train(&[&run[..], &["--live", ANY_PORT, "--live-rate", "max"]].concat(), &live);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // At real time 2000 steps would take 200 s.
    let wall_s = summary(&live)["wall_time_s"].as_f64().expect("wall_time_s");
    assert!(wall_s < 60.0, "max is unpaced: {wall_s:.1} s");
    assert_same_run_unwatched(&run, &live, &plain);
}

#[test]
fn a_taken_live_port_is_one_line_naming_address_and_port() {
    let taken = std::net::TcpListener::bind("127.0.0.1:0").expect("a port");
    let port = taken.local_addr().expect("its address").port();
    let dir = tempfile::tempdir().expect("tempdir");
    let address = format!("127.0.0.1:{port}");
    let o = quiet_train(&["--live", &address, "--steps", "5"], &dir.path().join("run"));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "the run fails");
    assert!(err.contains(&format!("cannot listen on {address}")), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(!dir.path().join("run").join("run.mcap").exists(), "it fails before writing the log");
}
