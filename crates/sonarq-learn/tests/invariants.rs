//! Property tests: invariants that hold after any sequence of steps and failures.

use proptest::prelude::*;
use sonarq_learn::{Agent, AgentConfig, PolicyKind};

fn policy() -> impl Strategy<Value = PolicyKind> {
    prop_oneof![Just(PolicyKind::Greedy), Just(PolicyKind::EpsilonGreedy), Just(PolicyKind::Softmax)]
}

/// One event: a step with reward 0, or a failure.
fn events() -> impl Strategy<Value = Vec<(bool, Vec<f64>)>> {
    prop::collection::vec((prop::bool::weighted(0.1), prop::collection::vec(-1.0f64..=1.0, 8)), 1..200)
}

proptest! {
    #[test]
    fn weights_unit_traces_bounded_q_finite_one_winner(
        seed in any::<u64>(),
        n_clusters in 1usize..40,
        lam in 0.0f64..=1.0,
        eta in 0.001f64..=1.0,
        policy in policy(),
        watkins_cut in any::<bool>(),
        events in events(),
    ) {
        let config = AgentConfig { n_clusters, lam, eta, policy, watkins_cut, ..AgentConfig::default() };
        let mut agent = Agent::new(config, seed).unwrap();
        for (fail, x) in &events {
            if *fail {
                let f = agent.fail(x, -1.0).unwrap();
                prop_assert!(f.cluster < n_clusters);
                prop_assert!(agent.traces().iter().flatten().all(|e| *e == 0.0));
            } else {
                let d = agent.step(x, 0.0).unwrap();
                prop_assert!(d.cluster < n_clusters && d.action < 3);
                prop_assert_eq!(agent.traces()[d.cluster][d.action], 1.0);
            }
            for (j, w) in agent.weights().iter().enumerate() {
                let norm = w.iter().map(|v| v * v).sum::<f64>().sqrt();
                prop_assert!((norm - 1.0).abs() < 1e-9, "row {} has norm {}", j, norm);
            }
            prop_assert!(agent.traces().iter().flatten().all(|e| (0.0..=1.0).contains(e)));
            prop_assert!(agent.q().iter().flatten().all(|q| q.is_finite()));
            let active = agent.traces().iter().flatten().filter(|e| **e == 1.0).count();
            prop_assert!(active <= 1, "exactly one trace is freshly set per step");
        }
    }

    #[test]
    fn winner_is_the_nearest_row_and_unique(seed in any::<u64>(), x in prop::collection::vec(-1.0f64..=1.0, 8)) {
        let mut agent = Agent::new(AgentConfig::default(), seed).unwrap();
        let k = agent.winner(&x).unwrap();
        let norm = x.iter().map(|v| v * v).sum::<f64>().sqrt();
        let xh: Vec<f64> = x.iter().map(|v| if norm > 0.0 { v / norm } else { 0.0 }).collect();
        let d = |w: &Vec<f64>| w.iter().zip(&xh).map(|(a, b)| (a - b).powi(2)).sum::<f64>();
        let weights = agent.weights();
        for (j, w) in weights.iter().enumerate() {
            prop_assert!(d(&weights[k]) <= d(w), "cluster {} is nearer than winner {}", j, k);
            if j < k {
                prop_assert!(d(w) > d(&weights[k]), "an earlier tie must win");
            }
        }
    }
}
