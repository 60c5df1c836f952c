//! Upper bounds on every size that allocates, and the checked arithmetic that sizes each table.
//!
//! Every count a config or a checkpoint declares is checked against its own limit, then the
//! tables it sizes against one memory budget per learner ([`MAX_TABLE_BYTES`]), before anything
//! is allocated; the products are computed in `u128` or with `checked_*`, so no value of any
//! `usize` overflows, panics or aborts. The limits allow every sensible experiment (a million
//! Kohonen clusters, thousands of inputs or actions, four million grid cells or features per
//! action) while keeping one learner's tables under a gigabyte.
//!
//! What the budget counts, per learner:
//!
//! | learner | bytes |
//! | --- | --- |
//! | kohonen, grow | `N·L·12` (weights in f64 and their f32 screen) + `N·M·16` (Q and traces) |
//! | grid | `bins^L·M·16` (Q and traces) |
//! | linear | `M·F·16` (weights and traces) |
//!
//! with N clusters (`max_clusters` for grow), L inputs, M actions and F features per action.

use crate::error::{LearnError, Result};

/// The most Kohonen clusters N (`agent.n_clusters`, `grow.max_clusters`).
pub const MAX_CLUSTERS: usize = 1_000_000;
/// The most inputs L (`agent.n_inputs`): sonars, or the beams of a laser scan.
pub const MAX_INPUTS: usize = 4096;
/// The most actions M (`agent.n_actions`).
pub const MAX_ACTIONS: usize = 1024;
/// The most grid cells `bins^L` of a [`GridQ`](crate::GridQ) (`grid.bins`).
pub const MAX_GRID_CELLS: usize = 1 << 22;
/// The most offset tilings of a [`LinearQ`](crate::LinearQ) (`linear.tilings`).
pub const MAX_TILINGS: usize = 1024;
/// The most tiles per dimension of a [`LinearQ`](crate::LinearQ) (`linear.tiles`).
pub const MAX_TILES: usize = 1 << 16;
/// The most features per action F of a [`LinearQ`](crate::LinearQ), implied by `linear.tilings`,
/// `linear.tiles`, `linear.pairs` and L.
pub const MAX_FEATURES: usize = 1 << 22;
/// The memory budget of one learner's tables (Q, traces, weights), bytes: 1 GiB.
pub const MAX_TABLE_BYTES: u64 = 1 << 30;

/// Bytes of one Kohonen weight: the f64 weight and its f32 copy in the screen.
pub(crate) const WEIGHT_BYTES: u128 = 12;
/// Bytes of one state-action pair (or one linear weight): its value and its trace, in f64.
pub(crate) const PAIR_BYTES: u128 = 16;

/// `a · b · c` without overflow (every `usize` fits a `u128` three times over).
pub(crate) fn product(a: usize, b: usize, c: u128) -> u128 {
    (a as u128).saturating_mul(b as u128).saturating_mul(c)
}

/// A byte count for messages (`1.5 GiB`); past `u64::MAX`, `more than 16 EiB`.
pub(crate) fn bytes_text(bytes: u128) -> String {
    u64::try_from(bytes).map_or_else(|_| "more than 16 EiB".to_owned(), sonarq_io::format_bytes)
}

/// The bytes of a Kohonen learner's tables: `N·L·12 + N·M·16`.
pub(crate) fn kohonen_bytes(clusters: usize, inputs: usize, actions: usize) -> u128 {
    product(clusters, inputs, WEIGHT_BYTES).saturating_add(product(clusters, actions, PAIR_BYTES))
}

/// Checks `value ≤ limit`; the error says what the value would `need`.
pub(crate) fn at_most(
    field: &'static str,
    value: usize,
    limit: usize,
    need: impl FnOnce() -> String,
) -> Result<()> {
    if value <= limit { Ok(()) } else { Err(LearnError::TooLarge { field, value, limit, need: need() }) }
}

/// Checks that tables of `need_bytes` fit [`MAX_TABLE_BYTES`]; the error names `what` and the
/// `sizes` that multiply up.
pub(crate) fn within_budget(
    what: &'static str,
    need_bytes: u128,
    sizes: impl FnOnce() -> String,
) -> Result<()> {
    if need_bytes <= u128::from(MAX_TABLE_BYTES) {
        Ok(())
    } else {
        Err(LearnError::OverBudget {
            what,
            sizes: sizes(),
            need_bytes: u64::try_from(need_bytes).unwrap_or(u64::MAX),
            budget_bytes: MAX_TABLE_BYTES,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn products_saturate_instead_of_overflowing() {
        assert_eq!(product(usize::MAX, usize::MAX, u128::MAX), u128::MAX);
        assert_eq!(product(3, 4, 16), 192);
        assert_eq!(kohonen_bytes(30, 8, 3), 30 * 8 * 12 + 30 * 3 * 16);
        assert_eq!(bytes_text(u128::MAX), "more than 16 EiB");
        assert_eq!(bytes_text(1 << 30), "1 GiB");
    }

    #[test]
    fn the_largest_tables_of_each_kind_fit_the_budget_with_the_papers_l_and_m() {
        let budget = u128::from(MAX_TABLE_BYTES);
        assert!(kohonen_bytes(MAX_CLUSTERS, 8, 3) <= budget, "a million clusters of the paper's agent");
        assert!(product(MAX_GRID_CELLS, 3, PAIR_BYTES) <= budget, "the largest grid");
        assert!(product(MAX_FEATURES, 3, PAIR_BYTES) <= budget, "the most features");
    }

    #[test]
    fn errors_name_the_field_the_value_the_limit_and_the_need() {
        let msg = at_most("agent.n_clusters", 1_000_000_000_000, MAX_CLUSTERS, || "Q and traces".into())
            .unwrap_err()
            .to_string();
        assert_eq!(msg, "`agent.n_clusters` = 1000000000000 exceeds the limit of 1000000 (Q and traces)");
        let msg = within_budget("a Q-table", 3 << 30, || "N × M".into()).unwrap_err().to_string();
        assert_eq!(msg, "a Q-table (N × M) would need 3 GiB, over the budget of 1 GiB per learner");
    }
}
