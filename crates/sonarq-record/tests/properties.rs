//! Invariants over arbitrary input: recording never panics, the finished file reads back whole,
//! counts match `finish()`, and log times strictly increase on every channel.

pub mod common;

use common::{assert_strictly_increasing_per_topic, counts, read_messages, scene, step};
use proptest::prelude::*;
use sonarq_record::{Event, EventKind, RecordConfig, Recorder};

/// One thing the caller may do.
#[derive(Debug, Clone)]
enum Op {
    Step { step: u64, pose: [f64; 3], bad_range: Option<(usize, f64)>, q: f64 },
    Event { step: u64, kind: u8 },
    Metrics { end_step: u64, value: f64 },
    Recovery { step: u64, poses: Vec<[f64; 3]> },
    Flush,
}

fn any_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -20.0..20.0f64,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(-0.0),
        1 => Just(1e300),
    ]
}

fn op() -> impl Strategy<Value = Op> {
    prop_oneof![
        6 => (0..500u64, [any_f64(), any_f64(), any_f64()], proptest::option::of((0..45usize, any_f64())), any_f64())
            .prop_map(|(step, pose, bad_range, q)| Op::Step { step, pose, bad_range, q }),
        2 => (0..500u64, 0..3u8).prop_map(|(step, kind)| Op::Event { step, kind }),
        1 => (0..500u64, any_f64()).prop_map(|(end_step, value)| Op::Metrics { end_step, value }),
        1 => (0..500u64, proptest::collection::vec([any_f64(), any_f64(), any_f64()], 0..4))
            .prop_map(|(step, poses)| Op::Recovery { step, poses }),
        1 => Just(Op::Flush),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn any_call_sequence_gives_a_consistent_readable_file(
        ops in proptest::collection::vec(op(), 0..60),
        every in 1..4u64,
        path_every in 0..4u64,
    ) {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("run.mcap");
        let config = RecordConfig { every, path_every, path_points: 5, ..RecordConfig::default() };
        let mut rec = Recorder::create(&path, &config, &scene()).expect("create");
        for op in ops {
            match op {
                Op::Step { step: s, pose, bad_range, q } => {
                    let mut st = step(s);
                    st.pose = pose;
                    st.q_row[1] = q;
                    if let Some((i, v)) = bad_range {
                        if let Some(r) = st.ranges.get_mut(i) { *r = v; } else { st.ranges.push(v); }
                    }
                    // Errors are allowed (non-finite geometry); panics are not.
                    let _ = rec.record_step(&st.record());
                }
                Op::Event { step, kind } => {
                    let kind = match kind {
                        0 => EventKind::Failure { bumped: true, danger: true },
                        1 => EventKind::Recovery { moves: 2 },
                        _ => EventKind::ExternalReset { moves: 40 },
                    };
                    rec.record_event(&Event { step, kind, detail: String::new() }).expect("events always record");
                }
                Op::Metrics { end_step, value } => {
                    let row = serde_json::json!({ "end_step": end_step, "distance_m": value, "coverage": value });
                    rec.record_metrics(end_step, &row).expect("a row of the same fields always records");
                }
                Op::Recovery { step, poses } => {
                    // Errors are allowed (non-finite poses); panics are not.
                    let _ = rec.record_recovery(step, &poses);
                }
                Op::Flush => rec.flush().expect("flush"),
            }
        }
        let stats = rec.finish().expect("finish");
        let bytes = std::fs::read(&path).expect("read");
        let (messages, err) = read_messages(&bytes, false);
        prop_assert!(err.is_none(), "reads to the end: {:?}", err);
        assert_strictly_increasing_per_topic(&messages);
        let stated: std::collections::BTreeMap<String, u64> =
            stats.messages_per_topic.into_iter().filter(|(_, n)| *n > 0).collect();
        prop_assert_eq!(counts(&messages), stated);
        prop_assert_eq!(stats.messages, messages.len() as u64);
        prop_assert_eq!(stats.bytes, bytes.len() as u64);
    }
}
