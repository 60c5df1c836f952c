//! Each equation of the learning core pinned on a hand-computed tiny case (N = 2, L = 2, M = 2).

#![expect(clippy::unwrap_used, reason = "test helpers fail loudly on any error")]

use sonarq_learn::{Agent, AgentConfig};

const S: f64 = std::f64::consts::FRAC_1_SQRT_2;

fn tiny(bootstrap_on_failure: bool) -> Agent {
    let config = AgentConfig {
        n_clusters: 2,
        n_inputs: 2,
        n_actions: 2,
        eta: 0.5,
        alpha: 0.5,
        gamma: 0.9,
        lam: 0.5,
        bootstrap_on_failure,
        ..AgentConfig::default()
    };
    let mut agent = Agent::new(config, 0).unwrap();
    agent.set_weights(&[vec![1.0, 0.0], vec![0.0, 1.0]]).unwrap();
    agent.set_q(&[vec![0.1, 0.2], vec![0.3, 0.0]]).unwrap();
    agent
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-12
}

#[test]
fn first_step_acts_greedily_marks_its_trace_and_makes_no_q_update() {
    let mut agent = tiny(false);
    let d = agent.step(&[2.0, 0.0], 0.0).unwrap();
    assert_eq!((d.cluster, d.action, d.td_error), (0, 1, None));
    assert_eq!(agent.q(), vec![vec![0.1, 0.2], vec![0.3, 0.0]], "no previous step: Q untouched");
    assert_eq!(agent.traces(), vec![vec![0.0, 1.0], vec![0.0, 0.0]]);
    assert_eq!(agent.previous(), Some((0, 1)));
}

#[test]
fn second_step_uses_the_previous_traces_then_decays_and_replaces() {
    let mut agent = tiny(false);
    agent.step(&[2.0, 0.0], 0.0).unwrap();
    let d = agent.step(&[0.0, 3.0], 0.0).unwrap();
    // δ = 0 + 0.9·max(0.3, 0) − Q[0,1] = 0.27 − 0.2
    assert_eq!((d.cluster, d.action), (1, 0));
    assert!(close(d.td_error.unwrap(), 0.07), "{d:?}");
    let q = agent.q();
    assert!(close(q[0][1], 0.2 + 0.5 * 0.07), "Q[0,1] moved by α·δ·e(t−1) = 0.035: {q:?}");
    assert_eq!((q[0][0], q[1][0], q[1][1]), (0.1, 0.3, 0.0), "untraced entries untouched");
    assert_eq!(agent.traces(), vec![vec![0.0, 0.5], vec![1.0, 0.0]]);
}

#[test]
fn kohonen_update_moves_only_the_winner_and_renormalises() {
    let mut agent = tiny(false);
    agent.step(&[0.6, 0.8], 0.0).unwrap(); // winner 1: (0,1) is nearer to (0.6, 0.8)
    let w = agent.weights();
    let moved = [0.3, 0.9];
    let n = (0.09_f64 + 0.81).sqrt();
    assert!(close(w[1][0], moved[0] / n) && close(w[1][1], moved[1] / n), "{w:?}");
    assert_eq!(w[0], vec![1.0, 0.0]);
}

#[test]
fn input_is_normalised_before_matching_and_learning() {
    let mut a = tiny(false);
    let mut b = tiny(false);
    a.step(&[0.6, 0.8], 0.0).unwrap();
    b.step(&[6.0, 8.0], 0.0).unwrap();
    assert_eq!(a.weights(), b.weights());
}

#[test]
fn terminal_failure_update_then_traces_and_previous_reset() {
    let mut agent = tiny(false);
    agent.step(&[2.0, 0.0], 0.0).unwrap();
    agent.step(&[0.0, 3.0], 0.0).unwrap();
    let f = agent.fail(&[1.0, 1.0], -1.0).unwrap();
    // winner: equal distance to both rows → lowest index 0; δ = −1 − Q[1,0] = −1.3
    assert_eq!(f.cluster, 0);
    assert!(close(f.td_error.unwrap(), -1.3), "{f:?}");
    let q = agent.q();
    assert!(close(q[0][1], 0.235 + 0.5 * -1.3 * 0.5), "{q:?}");
    assert!(close(q[1][0], 0.3 + 0.5 * -1.3), "{q:?}");
    let w0 = [1.0 + 0.5 * (S - 1.0), 0.5 * S];
    let n = (w0[0] * w0[0] + w0[1] * w0[1]).sqrt();
    let w = agent.weights();
    assert!(close(w[0][0], w0[0] / n) && close(w[0][1], w0[1] / n), "{w:?}");
    assert_eq!(agent.traces(), vec![vec![0.0; 2]; 2]);
    assert_eq!(agent.previous(), None);
}

#[test]
fn bootstrapped_failure_reads_eq9_literally() {
    let mut agent = tiny(true);
    agent.step(&[2.0, 0.0], 0.0).unwrap();
    agent.step(&[0.0, 3.0], 0.0).unwrap();
    let f = agent.fail(&[1.0, 1.0], -1.0).unwrap();
    // δ = −1 + 0.9·max Q[0] − Q[1,0] with max Q[0] = 0.235 after the previous step
    assert!(close(f.td_error.unwrap(), -1.0 + 0.9 * 0.235 - 0.3), "{f:?}");
}

#[test]
fn failure_without_previous_step_only_moves_the_winner() {
    let mut agent = tiny(false);
    let f = agent.fail(&[0.0, 1.0], -1.0).unwrap();
    assert_eq!((f.cluster, f.td_error), (1, None));
    assert_eq!(agent.q(), vec![vec![0.1, 0.2], vec![0.3, 0.0]]);
}

#[test]
fn after_a_failure_the_next_step_starts_a_new_trial() {
    let mut agent = tiny(false);
    agent.step(&[2.0, 0.0], 0.0).unwrap();
    agent.fail(&[2.0, 0.0], -1.0).unwrap();
    let d = agent.step(&[0.0, 1.0], 0.0).unwrap();
    assert_eq!(d.td_error, None, "no bootstrap across a failure");
}

#[test]
fn reset_traces_ends_the_trial_without_an_update() {
    let mut agent = tiny(false);
    agent.step(&[2.0, 0.0], 0.0).unwrap();
    let q = agent.q();
    agent.reset_traces();
    assert_eq!(agent.traces(), vec![vec![0.0; 2]; 2]);
    assert_eq!(agent.previous(), None);
    assert_eq!(agent.q(), q);
    assert_eq!(agent.step(&[0.0, 1.0], 0.0).unwrap().td_error, None);
}

#[test]
fn act_and_winner_do_not_learn() {
    let mut agent = tiny(false);
    let before = agent.clone();
    assert_eq!(agent.winner(&[0.0, 1.0]).unwrap(), 1);
    assert_eq!(agent.act(&[0.0, 1.0]).unwrap(), 0);
    assert_eq!(agent.act(&[1.0, 0.0]).unwrap(), 1);
    assert_eq!(agent, before);
}

#[test]
fn greedy_ties_go_to_the_lowest_action() {
    let mut agent = tiny(false);
    agent.set_q(&[vec![0.5, 0.5], vec![0.0, 0.0]]).unwrap();
    assert_eq!(agent.step(&[1.0, 0.0], 0.0).unwrap().action, 0);
}

#[test]
fn zero_input_stays_zero_and_is_matched_without_nan() {
    let mut agent = tiny(false);
    let d = agent.step(&[0.0, 0.0], 0.0).unwrap();
    assert!(d.cluster < 2);
    assert!(agent.weights().iter().flatten().all(|w| w.is_finite()));
}

#[test]
fn bad_inputs_are_errors_and_change_nothing() {
    let mut agent = tiny(false);
    let before = agent.clone();
    let msg = agent.step(&[1.0], 0.0).unwrap_err().to_string();
    assert!(msg.contains("1 elements, expected 2"), "{msg}");
    let msg = agent.step(&[1.0, f64::NAN], 0.0).unwrap_err().to_string();
    assert!(msg.contains("element 1") && msg.contains("NaN"), "{msg}");
    assert!(agent.fail(&[f64::INFINITY, 0.0], -1.0).is_err());
    assert!(agent.step(&[1.0, 0.0], f64::NAN).is_err());
    assert!(agent.act(&[1.0, 0.0, 0.0]).is_err());
    assert!(agent.set_weights(&[vec![1.0, 0.0]]).is_err(), "one row for two clusters");
    assert!(agent.set_q(&[vec![0.0, f64::NAN], vec![0.0, 0.0]]).is_err());
    assert_eq!(agent, before);
}
