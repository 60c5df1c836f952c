//! Issue 16: huge sizes panicked ("capacity overflow") or aborted (a 64 TB allocation) — through
//! `--clusters`, `[agent] n_clusters`, `[grow] max_clusters`, Python keywords (`n_actions = 2**63`
//! wrapped to an empty table, then `act` panicked) and a 12 KB checkpoint claiming a billion
//! inputs. Every size that allocates now has a limit, checked with checked arithmetic in config
//! validation, in each learner's `new` and in checkpoint loading, before anything is allocated.

#![expect(clippy::unwrap_used, reason = "test helpers fail loudly on any error")]

use std::path::Path;

use proptest::prelude::*;
use sonarq_learn::{
    Agent, AgentConfig, AnyLearner, GridConfig, GridQ, GrowConfig, GrowQ, LearnError, Learner, LinearConfig,
    LinearQ, MAX_ACTIONS, MAX_CLUSTERS, MAX_FEATURES, MAX_GRID_CELLS, MAX_INPUTS, MAX_TILES, MAX_TILINGS,
};

/// Every size key a config or checkpoint declares.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Key {
    Clusters,
    Inputs,
    Actions,
    Bins,
    Tilings,
    Tiles,
    MaxClusters,
}

const KEYS: [Key; 7] =
    [Key::Clusters, Key::Inputs, Key::Actions, Key::Bins, Key::Tilings, Key::Tiles, Key::MaxClusters];

/// The parameters of every learner, defaults but for one key.
#[derive(Debug, Clone, Default)]
struct Sizes {
    agent: AgentConfig,
    grid: GridConfig,
    linear: LinearConfig,
    grow: GrowConfig,
}

impl Key {
    /// The field named in errors.
    fn field(self) -> &'static str {
        match self {
            Key::Clusters => "agent.n_clusters",
            Key::Inputs => "agent.n_inputs",
            Key::Actions => "agent.n_actions",
            Key::Bins => "grid.bins",
            Key::Tilings => "linear.tilings",
            Key::Tiles => "linear.tiles",
            Key::MaxClusters => "grow.max_clusters",
        }
    }

    /// The largest valid value, all other parameters at their defaults (L = 8, M = 3, 8
    /// tilings, 4 tiles, pairs).
    fn limit(self) -> usize {
        match self {
            Key::Clusters | Key::MaxClusters => MAX_CLUSTERS,
            Key::Inputs => MAX_INPUTS,
            Key::Actions => MAX_ACTIONS,
            // 6^8 = 1.7 M cells; 7^8 = 5.8 M > 2^22
            Key::Bins => 6,
            Key::Tilings => MAX_TILINGS,
            // 8 inputs × 8 tilings × (t + 1) + 7 pairs × 8 tilings × (t + 1)² ≤ 2^22 up to t = 272
            Key::Tiles => 272,
        }
    }

    fn sizes(self, value: usize) -> Sizes {
        let mut s = Sizes::default();
        match self {
            Key::Clusters => s.agent.n_clusters = value,
            Key::Inputs => s.agent.n_inputs = value,
            Key::Actions => s.agent.n_actions = value,
            Key::Bins => s.grid.bins = value,
            Key::Tilings => s.linear.tilings = value,
            Key::Tiles => s.linear.tiles = value,
            Key::MaxClusters => s.grow.max_clusters = value,
        }
        s
    }
}

impl Sizes {
    /// The validation of the learner `key` belongs to (the agent's keys: the Kohonen agent's).
    fn validate(&self, key: Key) -> Result<(), LearnError> {
        self.agent.validate()?;
        match key {
            Key::Clusters | Key::Inputs | Key::Actions => Ok(()),
            Key::Bins => self.grid.validate(&self.agent),
            Key::Tilings | Key::Tiles => self.linear.validate(&self.agent),
            Key::MaxClusters => self.grow.validate(&self.agent),
        }
    }

    /// The learner `key` belongs to, built.
    fn build(&self, key: Key) -> Result<AnyLearner, LearnError> {
        let agent = self.agent.clone();
        Ok(match key {
            Key::Clusters | Key::Inputs | Key::Actions => Agent::new(agent, 1)?.into(),
            Key::Bins => GridQ::new(agent, self.grid, 1)?.into(),
            Key::Tilings | Key::Tiles => LinearQ::new(agent, self.linear, 1)?.into(),
            Key::MaxClusters => GrowQ::new(agent, self.grow, 1)?.into(),
        })
    }

    /// A small, valid checkpoint of `key`'s learner (defaults, a few clusters).
    fn checkpoint(key: Key) -> serde_json::Value {
        let small =
            Sizes { agent: AgentConfig { n_clusters: 3, ..AgentConfig::default() }, ..Sizes::default() };
        let small = match key {
            Key::Bins => Sizes { grid: GridConfig { bins: 2 }, ..small },
            Key::MaxClusters => Sizes { grow: GrowConfig { max_clusters: 4, threshold: 0.3 }, ..small },
            Key::Tilings | Key::Tiles => {
                Sizes { linear: LinearConfig { tilings: 2, tiles: 2, ..LinearConfig::default() }, ..small }
            }
            _ => small,
        };
        serde_json::from_str(&small.build(key).unwrap().checkpoint_json()).unwrap()
    }
}

/// Where the key sits in a checkpoint.
fn pointer(key: Key) -> &'static str {
    match key {
        Key::Clusters => "/config/n_clusters",
        Key::Inputs => "/config/n_inputs",
        Key::Actions => "/config/n_actions",
        Key::Bins => "/grid/bins",
        Key::Tilings => "/linear/tilings",
        Key::Tiles => "/linear/tiles",
        Key::MaxClusters => "/grow/max_clusters",
    }
}

/// 0, 1, each limit ± 1, 2^32, 2^63, `u64::MAX`, `usize::MAX`, and anything else.
fn size() -> impl Strategy<Value = usize> {
    let limits =
        [MAX_CLUSTERS, MAX_INPUTS, MAX_ACTIONS, MAX_TILINGS, MAX_TILES, MAX_FEATURES, MAX_GRID_CELLS, 6, 272];
    let mut special = vec![0, 1, 2, 1 << 32, 1 << 63, usize::try_from(u64::MAX).unwrap(), usize::MAX];
    special.extend(limits.iter().flat_map(|&l| [l - 1, l, l + 1]));
    prop_oneof![3 => proptest::sample::select(special), 1 => any::<usize>(), 1 => 0_usize..5000]
}

/// The error for a value over the limit names the field, the value and the limit.
fn assert_names(err: &LearnError, key: Key, value: usize) {
    let msg = err.to_string();
    match err {
        // Tiles within their own limit can still imply too many features: named with the tiles.
        LearnError::TooLarge { field: "linear features per action", value: features, limit, .. } => {
            assert_eq!(key, Key::Tiles, "{msg}");
            assert!(*limit == MAX_FEATURES && *features > MAX_FEATURES, "{msg}");
            assert!(msg.contains(&format!("`linear.tiles` = {value}")), "{msg}");
        }
        LearnError::TooLarge { field, value: v, limit, .. } => {
            assert_eq!((*field, *v), (key.field(), value), "{msg}");
            assert!(*limit < value, "{msg}");
            assert!(msg.contains(&format!("exceeds the limit of {limit}")), "{msg}");
        }
        LearnError::InvalidConfig { field, .. } => assert_eq!((*field, value), (key.field(), 0), "{msg}"),
        other => panic!("{key:?} = {value}: unexpected {other}"),
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// Validation accepts exactly the values up to the limit, and names the field otherwise.
    #[test]
    fn validation_accepts_up_to_the_limit_and_names_the_field_beyond(key_index in 0..KEYS.len(), value in size()) {
        let key = KEYS[key_index];
        let sizes = key.sizes(value);
        match sizes.validate(key) {
            Ok(()) => prop_assert!((1..=key.limit()).contains(&value), "{key:?} = {value} accepted"),
            Err(err) => {
                prop_assert!(!(1..=key.limit()).contains(&value), "{key:?} = {value}: {err}");
                assert_names(&err, key, value);
            }
        }
    }

    /// `new` refuses what validation refuses, with the same error and nothing allocated; small
    /// valid sizes build (large valid ones: `each_learner_builds_at_its_limits`).
    #[test]
    fn new_refuses_what_validation_refuses(key_index in 0..KEYS.len(), value in size()) {
        let key = KEYS[key_index];
        let sizes = key.sizes(value);
        match sizes.validate(key) {
            Err(err) => prop_assert_eq!(sizes.build(key).unwrap_err().to_string(), err.to_string()),
            Ok(()) if value <= 5000 => {
                let mut learner = sizes.build(key).unwrap();
                let x = vec![0.3; learner.agent_config().n_inputs];
                let d = learner.act(&x).unwrap();
                prop_assert!(d.action < learner.agent_config().n_actions);
            }
            Ok(()) => {}
        }
    }

    /// A small checkpoint claiming any size is refused (or, claiming its true size, loaded) with
    /// a clear error: over the limit, the field; within it, the table that disagrees.
    #[test]
    fn checkpoints_claiming_any_size_are_refused_before_anything_is_built(
        key_index in 0..KEYS.len(),
        value in size(),
    ) {
        let key = KEYS[key_index];
        let mut v = Sizes::checkpoint(key);
        let truth = v.pointer(pointer(key)).unwrap().as_u64().unwrap();
        *v.pointer_mut(pointer(key)).unwrap() = (value as u64).into();
        let result = AnyLearner::from_checkpoint_json(&v.to_string(), Path::new("claim.json"));
        if value as u64 == truth {
            prop_assert!(result.is_ok());
        } else {
            let err = result.unwrap_err();
            let msg = err.to_string();
            prop_assert!(matches!(err, LearnError::InvalidCheckpoint { .. }), "{msg}");
            prop_assert!(msg.contains("claim.json"), "{msg}");
            let named = [key.field(), "weights", "`q`", "traces", "previous", "linear features", "budget"];
            prop_assert!(named.iter().any(|n| msg.contains(n)), "{key:?} = {value}: {msg}");
            // Over the limit, the field is named (the checkpoint's linear learner has 2
            // tilings, not 8, so its tiles may go further before the features are too many).
            let over = if key == Key::Tiles { value > MAX_TILES } else { value > key.limit() };
            if over {
                prop_assert!(msg.contains(&format!("`{}` = {value} exceeds the limit", key.field())), "{msg}");
            }
        }
    }
}

#[test]
fn each_learner_builds_at_its_limits_and_refuses_one_more() {
    for key in KEYS {
        let sizes = key.sizes(key.limit());
        let learner = sizes.build(key).unwrap_or_else(|e| panic!("{key:?} at its limit: {e}"));
        assert!(learner.size() >= 1);
        drop(learner);
        let err = key.sizes(key.limit() + 1).build(key).unwrap_err();
        assert_names(&err, key, key.limit() + 1);
    }
}

#[test]
fn the_reported_cases_are_clear_errors() {
    let agent = |c: AgentConfig| Agent::new(c, 0).unwrap_err().to_string();
    let msg = agent(AgentConfig { n_clusters: 1_000_000_000_000, ..AgentConfig::default() });
    assert_eq!(
        msg,
        "`agent.n_clusters` = 1000000000000 exceeds the limit of 1000000 (Q and traces would need 43.7 TiB)"
    );
    let msg = agent(AgentConfig { n_clusters: usize::MAX, ..AgentConfig::default() });
    assert!(msg.contains("18446744073709551615") && msg.contains("more than 16 EiB"), "{msg}");
    let msg = agent(AgentConfig { n_actions: 1 << 63, ..AgentConfig::default() });
    assert!(msg.contains("`agent.n_actions` = 9223372036854775808 exceeds the limit of 1024"), "{msg}");
    let linear = LinearConfig { tilings: 1 << 63, ..LinearConfig::default() };
    let msg = LinearQ::new(AgentConfig::default(), linear, 0).unwrap_err().to_string();
    assert!(msg.starts_with("`linear.tilings` = 9223372036854775808 exceeds the limit of 1024"), "{msg}");
    let grow = GrowConfig { max_clusters: 1_000_000_000_000, ..GrowConfig::default() };
    let msg = GrowQ::new(AgentConfig::default(), grow, 0).unwrap_err().to_string();
    assert!(msg.contains("`grow.max_clusters` = 1000000000000 exceeds the limit of 1000000"), "{msg}");
    // Each within its limit, together over the budget of one learner.
    let wide = AgentConfig { n_clusters: MAX_CLUSTERS, n_inputs: MAX_INPUTS, ..AgentConfig::default() };
    let err = wide.validate().unwrap_err();
    assert!(matches!(err, LearnError::OverBudget { budget_bytes: 1_073_741_824, .. }), "{err}");
    assert!(err.to_string().contains("`agent.n_clusters` = 1000000 × (`agent.n_inputs` = 4096"), "{err}");
}

/// A 12 KB checkpoint claiming `n_inputs` = 10^9 with arrays of the true length.
fn billion_inputs_claim() -> String {
    let agent = Agent::new(AgentConfig { n_clusters: 40, ..AgentConfig::default() }, 4).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&agent.to_checkpoint_json()).unwrap();
    v["config"]["n_inputs"] = 1_000_000_000.into();
    v.to_string()
}

/// Set in the child process that runs under a memory limit.
const UNDER_LIMIT: &str = "SONARQ_TEST_UNDER_MEMORY_LIMIT";

#[test]
fn a_small_checkpoint_claiming_a_billion_inputs_is_refused_within_256_mib() {
    if std::env::var_os(UNDER_LIMIT).is_none() && cfg!(unix) {
        // Run this very test again in a child whose address space is capped at 256 MiB: any
        // allocation sized by the claim (8 GB per weight row) would abort it.
        let exe = std::env::current_exe().unwrap();
        let name = "a_small_checkpoint_claiming_a_billion_inputs_is_refused_within_256_mib";
        let status = std::process::Command::new("sh")
            .arg("-c")
            .arg("ulimit -v 262144 && exec \"$0\" --exact \"$1\" --test-threads=1 --quiet")
            .arg(exe)
            .arg(name)
            .env(UNDER_LIMIT, "1")
            .status()
            .unwrap();
        assert!(status.success(), "the load must not allocate what the checkpoint claims: {status}");
        return;
    }
    let text = billion_inputs_claim();
    assert!(text.len() < 16 * 1024, "a small file: {} bytes", text.len());
    let err = AnyLearner::from_checkpoint_json(&text, Path::new("claim.json")).unwrap_err();
    let msg = err.to_string();
    assert!(matches!(err, LearnError::InvalidCheckpoint { .. }), "{msg}");
    assert!(msg.contains("`agent.n_inputs` = 1000000000 exceeds the limit of 4096"), "{msg}");
}

#[test]
fn claims_within_the_limits_are_checked_against_the_arrays_they_come_with() {
    let mut v: serde_json::Value = serde_json::from_str(&billion_inputs_claim()).unwrap();
    v["config"]["n_inputs"] = MAX_INPUTS.into();
    let msg = AnyLearner::from_checkpoint_json(&v.to_string(), Path::new("c.json")).unwrap_err().to_string();
    assert!(msg.contains("`weights` has shape (40, 8), expected (40, 4096)"), "{msg}");
    v["config"]["n_inputs"] = 8.into();
    v["config"]["n_clusters"] = MAX_CLUSTERS.into();
    let msg = AnyLearner::from_checkpoint_json(&v.to_string(), Path::new("c.json")).unwrap_err().to_string();
    assert!(msg.contains("`weights` has shape (40, 8), expected (1000000, 8)"), "{msg}");
}
