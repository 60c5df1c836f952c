//! The Q(λ) update of DESIGN.md on one discrete state, shared by every tabular learner (the
//! Kohonen agent, the uniform grid, the growing layer): they differ only in how they find the
//! state.

use rand::Rng;

use crate::config::AgentConfig;
use crate::policy::select_action;
use crate::qtable::{QTable, argmax};

/// `step` items 2–4 for state `k`: the action (greedy or the configured policy); if a previous
/// (k′, a′) exists, `δ = r + γ·max Q[k] − Q[k′, a′]` and `Q += α·δ·e` with the traces as they
/// were; then `e ← λ·e` (or `e ← 0` on a non-greedy action with Watkins's cut) and
/// `e[k, a] ← 1`. Returns the action and δ (`None` on a trial's first step). The caller then
/// sets previous ← (k, a).
#[inline]
pub fn learn_step(
    table: &mut QTable,
    k: usize,
    previous: Option<(usize, usize)>,
    reward: f64,
    config: &AgentConfig,
    rng: &mut impl Rng,
) -> (usize, Option<f64>) {
    let row = table.row(k);
    let greedy = argmax(row);
    // The greedy action's value is max Q[k] itself (the first of any equal maxima).
    let max_q = row[greedy];
    let action = select_action(row, greedy, config, rng);
    let explored = row[action] < max_q;
    let td_error = previous.map(|(kp, ap)| reward + config.gamma * max_q - table.get(kp, ap));
    let alpha_delta = td_error.map_or(0.0, |delta| config.alpha * delta);
    if config.watkins_cut && explored {
        table.apply_td(alpha_delta);
        table.clear_traces();
    } else {
        table.apply_td_and_decay(alpha_delta, config.lam);
    }
    table.mark(k, action);
    (action, td_error)
}

/// `fail` item 2 for the failure state `k`: if a previous (k′, a′) exists, `δ = r − Q[k′, a′]`
/// (terminal), or `δ = r + γ·max Q[k] − Q[k′, a′]` with `bootstrap_on_failure`, and
/// `Q += α·δ·e`. Returns δ. The caller then clears the traces and the previous step.
pub fn learn_failure(
    table: &mut QTable,
    k: usize,
    previous: Option<(usize, usize)>,
    reward: f64,
    config: &AgentConfig,
) -> Option<f64> {
    previous.map(|(kp, ap)| {
        let bootstrap = if config.bootstrap_on_failure { config.gamma * table.max(k) } else { 0.0 };
        let delta = reward + bootstrap - table.get(kp, ap);
        table.apply_td(config.alpha * delta);
        delta
    })
}
