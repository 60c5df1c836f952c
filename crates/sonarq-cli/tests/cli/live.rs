//! `train --live` end to end with a real WebSocket viewer (sonarq-record's test viewer, written
//! from the Foxglove WebSocket protocol spec): the URL on stderr, every topic of the run's
//! `run.mcap` advertised with its schema, the file's messages; real time held to 10 steps a
//! second; a taken port named.

use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::time::Duration;

use foxglove::messages::{FrameTransform, LaserScan};
use prost::Message as _;

use crate::common::{summary, train};

#[path = "../../../sonarq-record/tests/common/viewer.rs"]
mod viewer;

use viewer::{Viewer, file_channels};

const TIMEOUT: Duration = Duration::from_secs(60);

#[test]
fn train_live_serves_every_topic_of_its_run_mcap() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("run");
    let mut child = Command::new(env!("CARGO_BIN_EXE_train"))
        .args(["--live", "--set", "live.port=0", "--steps", "30", "--window", "10", "--record", "every"])
        .arg("--out")
        .arg(&out)
        .stderr(Stdio::piped())
        .stdout(Stdio::null())
        .spawn()
        .expect("train starts");
    let stderr = child.stderr.take().expect("piped stderr");
    let (url_tx, url_rx) = mpsc::channel();
    let lines = std::thread::spawn(move || {
        let mut all = Vec::new();
        for line in BufReader::new(stderr).lines().map_while(Result::ok) {
            if let Some(rest) = line.strip_prefix("live view: ") {
                let url = rest.split_whitespace().next().unwrap_or_default().to_owned();
                let _ = url_tx.send(url);
            }
            all.push(line);
        }
        all
    });
    let url = url_rx.recv_timeout(TIMEOUT).expect("the live view's URL on stderr");
    assert!(url.starts_with("ws://127.0.0.1:") && !url.ends_with(":0"), "a real port: {url}");
    let mut viewer = Viewer::connect(&url);
    viewer.read_until(TIMEOUT, |v| v.closed);
    let status = child.wait().expect("train ends");
    let stderr = lines.join().expect("stderr reader").join("\n");
    assert!(status.success(), "{stderr}");
    assert!(stderr.contains("(in Foxglove: Open connection)"), "{stderr}");
    assert!(viewer.closed, "the run's end closes the connection");

    let bytes = std::fs::read(out.join("run.mcap")).expect("run.mcap");
    assert_eq!(viewer.channels_by_topic(), file_channels(&bytes), "exactly run.mcap's channels and schemas");
    let scans = viewer.on("/sonar/0");
    assert!(!scans.is_empty(), "scans arrive");
    for r in &scans {
        let scan = LaserScan::decode(r.data.as_slice()).expect("a LaserScan, as the schema says");
        assert_eq!(scan.frame_id, "sonar_0");
    }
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
}

#[test]
fn live_real_time_runs_ten_steps_a_second() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("run");
    let out_arg = out.display().to_string();
    let o = train(&[
        "--live",
        "--set",
        "live.port=0",
        "--steps",
        "21",
        "--record",
        "off",
        "--quiet",
        "--out",
        &out_arg,
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(o.stderr.is_empty(), "--quiet hides the URL too: {}", String::from_utf8_lossy(&o.stderr));
    // 21 steps are 20 periods of 100 ms after the first (loose bounds: the machine is shared).
    let wall_s = summary(&out)["wall_time_s"].as_f64().expect("wall_time_s");
    let rate = 20.0 / wall_s;
    assert!((6.0..=10.2).contains(&rate), "{rate:.2} steps/s over {wall_s:.2} s, want about 10");
}

#[test]
fn live_max_does_not_pace_the_run() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("run");
    let out_arg = out.display().to_string();
    let o = train(&[
        "--live",
        "--set",
        "live.port=0",
        "--set",
        "live.rate=max",
        "--steps",
        "2000",
        "--record",
        "off",
        "--quiet",
        "--out",
        &out_arg,
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // At real time 2000 steps would take 200 s.
    let wall_s = summary(&out)["wall_time_s"].as_f64().expect("wall_time_s");
    assert!(wall_s < 60.0, "max is unpaced: {wall_s:.1} s");
}

#[test]
fn a_taken_live_port_is_one_line_naming_address_and_port() {
    let taken = std::net::TcpListener::bind("127.0.0.1:0").expect("a port");
    let port = taken.local_addr().expect("its address").port();
    let dir = tempfile::tempdir().expect("tempdir");
    let out_arg = dir.path().join("run").display().to_string();
    let o = train(&[
        "--live",
        "--set",
        &format!("live.port={port}"),
        "--steps",
        "5",
        "--quiet",
        "--out",
        &out_arg,
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "the run fails");
    assert!(err.contains(&format!("cannot listen on 127.0.0.1:{port}")), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(!dir.path().join("run").join("run.mcap").exists(), "it fails before writing the log");
}
