//! Action selection: the paper's greedy policy and two stochastic ones (its future work).

use rand::{Rng, RngExt};

use crate::config::{AgentConfig, PolicyKind};

/// Picks an action from one cluster's Q row according to the configured policy, given its
/// greedy action `greedy = argmax(q_row)`.
///
/// Greedy draws no random numbers; ε-greedy draws one uniform per call (and one more when it
/// explores); softmax draws one uniform per call. The draw count is thus fixed by the policy and
/// the outcome, never by timing, so a seed fixes the run.
#[inline]
pub fn select_action(q_row: &[f64], greedy: usize, config: &AgentConfig, rng: &mut impl Rng) -> usize {
    match config.policy {
        PolicyKind::Greedy => greedy,
        PolicyKind::EpsilonGreedy => {
            if rng.random::<f64>() < config.epsilon {
                rng.random_range(0..q_row.len())
            } else {
                greedy
            }
        }
        PolicyKind::Softmax => softmax_sample(q_row, config.temperature, rng.random::<f64>()),
    }
}

/// Samples `p_i ∝ exp(Q_i / T)` by inverting the CDF at `u ∈ [0, 1)`.
///
/// Shifted by `max Q` so that no exponent overflows.
pub fn softmax_sample(q_row: &[f64], temperature: f64, u: f64) -> usize {
    let max = q_row.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let weight = |q: f64| ((q - max) / temperature).exp();
    let total: f64 = q_row.iter().map(|&q| weight(q)).sum();
    let mut target = u * total;
    for (i, &q) in q_row.iter().enumerate() {
        target -= weight(q);
        if target < 0.0 {
            return i;
        }
    }
    q_row.len() - 1
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn frequencies(config: &AgentConfig, q: &[f64], n: usize) -> Vec<f64> {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut counts = vec![0usize; q.len()];
        for _ in 0..n {
            counts[select_action(q, crate::qtable::argmax(q), config, &mut rng)] += 1;
        }
        counts.iter().map(|&c| c as f64 / n as f64).collect()
    }

    #[test]
    fn greedy_is_argmax() {
        let c = AgentConfig::default();
        assert_eq!(frequencies(&c, &[0.0, 0.5, 0.2], 10), vec![0.0, 1.0, 0.0]);
    }

    #[test]
    fn epsilon_greedy_explores_at_rate_epsilon() {
        let c = AgentConfig { policy: PolicyKind::EpsilonGreedy, epsilon: 0.3, ..AgentConfig::default() };
        let f = frequencies(&c, &[0.0, 0.5, 0.2], 60_000);
        // greedy share = 1 − ε + ε/3 = 0.8; each other = 0.1
        assert!((f[1] - 0.8).abs() < 0.01, "{f:?}");
        assert!((f[0] - 0.1).abs() < 0.01, "{f:?}");
    }

    #[test]
    fn softmax_matches_boltzmann_probabilities() {
        let c = AgentConfig { policy: PolicyKind::Softmax, temperature: 0.5, ..AgentConfig::default() };
        let q = [0.0, 0.5, -0.5];
        let f = frequencies(&c, &q, 60_000);
        let w: Vec<f64> = q.iter().map(|v| (v / 0.5_f64).exp()).collect();
        let total: f64 = w.iter().sum();
        for (fi, wi) in f.iter().zip(&w) {
            assert!((fi - wi / total).abs() < 0.01, "{f:?}");
        }
    }

    #[test]
    fn softmax_survives_huge_values() {
        assert_eq!(softmax_sample(&[1e300, -1e300], 1e-3, 0.5), 0);
        assert_eq!(softmax_sample(&[0.0, 0.0], 1.0, 0.999_999), 1);
    }
}
