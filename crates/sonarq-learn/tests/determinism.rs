//! One seed fixes a whole run, bit for bit.

#![expect(clippy::unwrap_used, reason = "test helpers fail loudly on any error")]

use sonarq_learn::{Agent, AgentConfig, PolicyKind};

fn digest(agent: &Agent) -> Vec<u64> {
    let mut bits: Vec<u64> = agent.weights().iter().flatten().map(|v| v.to_bits()).collect();
    bits.extend(agent.q().iter().flatten().map(|v| v.to_bits()));
    bits.extend(agent.traces().iter().flatten().map(|v| v.to_bits()));
    bits
}

fn run(seed: u64, policy: PolicyKind) -> (Vec<usize>, Vec<u64>) {
    let config = AgentConfig { policy, epsilon: 0.2, ..AgentConfig::default() };
    let mut agent = Agent::new(config, seed).unwrap();
    let mut actions = Vec::new();
    for t in 0..3_000u32 {
        let phase = f64::from(t) * 0.013;
        let x: Vec<f64> = (0..8).map(|i| (phase * f64::from(i + 1)).sin()).collect();
        if t % 97 == 96 {
            agent.fail(&x, -1.0).unwrap();
        } else {
            actions.push(agent.step(&x, 0.0).unwrap().action);
        }
    }
    (actions, digest(&agent))
}

#[test]
fn same_seed_gives_bit_identical_agents_at_creation() {
    let a = Agent::new(AgentConfig::default(), 99).unwrap();
    let b = Agent::new(AgentConfig::default(), 99).unwrap();
    assert_eq!(digest(&a), digest(&b));
    let c = Agent::new(AgentConfig::default(), 100).unwrap();
    assert_ne!(digest(&a), digest(&c), "a different seed gives a different agent");
}

#[test]
fn initial_q_lies_in_the_papers_interval() {
    let a = Agent::new(AgentConfig { n_clusters: 1000, ..AgentConfig::default() }, 1).unwrap();
    let q: Vec<f64> = a.q().into_iter().flatten().collect();
    assert!(q.iter().all(|v| (-0.1..=0.1).contains(v)));
    let mean = q.iter().sum::<f64>() / q.len() as f64;
    assert!(mean.abs() < 0.01, "uniform, centred: mean {mean}");
}

#[test]
fn same_seed_gives_the_same_run_for_every_policy() {
    for policy in [PolicyKind::Greedy, PolicyKind::EpsilonGreedy, PolicyKind::Softmax] {
        assert_eq!(run(5, policy), run(5, policy), "{policy:?}");
    }
    assert_ne!(run(5, PolicyKind::Softmax).0, run(6, PolicyKind::Softmax).0);
}
