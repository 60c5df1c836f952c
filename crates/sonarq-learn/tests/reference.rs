//! The agent against a dense, literal implementation of DESIGN.md, step by step.

#![expect(clippy::unwrap_used, reason = "test helpers fail loudly on any error")]

mod common;

use common::{Reference, input_stream};
use sonarq_learn::{Agent, AgentConfig};

fn reference_of(agent: &Agent) -> Reference {
    let c = agent.config();
    Reference {
        w: agent.weights(),
        q: agent.q(),
        e: agent.traces(),
        prev: agent.previous(),
        eta: c.eta,
        alpha: c.alpha,
        gamma: c.gamma,
        lam: c.lam,
        bootstrap_on_failure: c.bootstrap_on_failure,
    }
}

fn max_abs_diff(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    a.iter().flatten().zip(b.iter().flatten()).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

fn compare(config: AgentConfig, steps: usize, fail_every: usize) -> f64 {
    let mut agent = Agent::new(config, 11).unwrap();
    let mut reference = reference_of(&agent);
    let mut worst: f64 = 0.0;
    for (t, x) in input_stream(5, steps, agent.config().n_inputs).iter().enumerate() {
        if t % fail_every == fail_every - 1 {
            agent.fail(x, -1.0).unwrap();
            reference.fail(x, -1.0);
        } else {
            let a = agent.step(x, 0.0).unwrap().action;
            assert_eq!(a, reference.step(x, 0.0), "action differs at step {t}");
        }
        worst = worst
            .max(max_abs_diff(&agent.q(), &reference.q))
            .max(max_abs_diff(&agent.weights(), &reference.w))
            .max(max_abs_diff(&agent.traces(), &reference.e));
    }
    worst
}

#[test]
fn paper_defaults_track_the_reference_and_the_trace_flush_costs_under_1e_6() {
    let worst = compare(AgentConfig::default(), 20_000, 37);
    assert!(worst < 1e-6, "largest deviation {worst:e}");
}

#[test]
fn slow_traces_and_bootstrapped_failures_track_the_reference() {
    let config =
        AgentConfig { lam: 0.9, bootstrap_on_failure: true, n_clusters: 5, ..AgentConfig::default() };
    let worst = compare(config, 5_000, 23);
    assert!(worst < 1e-9, "largest deviation {worst:e}");
}

#[test]
fn full_traces_with_lambda_one_track_the_reference() {
    let config = AgentConfig { lam: 1.0, n_clusters: 4, n_actions: 2, ..AgentConfig::default() };
    let worst = compare(config, 2_000, 101);
    assert!(worst < 1e-9, "largest deviation {worst:e}");
}
