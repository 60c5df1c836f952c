//! `Env`: one robot in one world — actions in, sonar readings and a sparse penalty out, with
//! rule-based recovery after each failure (DESIGN.md "Simulator").

use std::sync::Arc;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::error::{Lower, Result, SimError, check_clearance, check_count, check_within};
use crate::escape::{self, Escape, EscapeConfig, EscapeMemory};
use crate::motion::{self, Action, AfterStoppedTurn, Around, MIN_CLEARANCE_M, TurnThenDrive};
use crate::movers::{Movers, MoversState, Obstruction};
use crate::narrow::Part;
use crate::pose::Pose;
use crate::recovery::{Bump, RecoveryMove, RecoveryOutcome, RecoveryRules, RecoveryState};
use crate::robot::{Robot, RobotConfig};
use crate::sonar::{SonarArray, SonarConfig};
use crate::world::World;

/// Clearance (metres) a random start or reset pose keeps from every obstacle, on top of the
/// safe-zone condition on its readings.
const RANDOM_POSE_CLEARANCE_M: f64 = 0.05;

/// Largest accepted `danger_zone_m`, `safe_margin_m` and `front_clearance_m`, in metres (each
/// must also keep the safe zone under the sonar's range).
pub const MAX_ZONE_M: f64 = 10.0;

/// Largest accepted `recovery_back_off_m` (one recovery move's drive), in metres.
pub const MAX_RECOVERY_BACK_OFF_M: f64 = 1.0;

/// Largest accepted `recovery_turn_deg` (one recovery move's turn), in degrees.
pub const MAX_RECOVERY_TURN_DEG: f64 = 180.0;

/// Most rule moves one recovery may take (`max_recovery_moves`).
pub const MAX_RECOVERY_MOVES: usize = 100_000;

/// Longest accepted `step_s` (the simulated duration of one policy step), in seconds.
pub const MAX_STEP_S: f64 = 3600.0;

/// Everything configurable about an [`Env`]; `Default` gives the DESIGN.md defaults.
///
/// In TOML (every key optional):
/// ```toml
/// danger_zone_m = 0.15
/// safe_margin_m = 0.10
/// front_clearance_m = 0.5
/// max_recovery_moves = 200
/// step_s = 0.1
/// actions = [{ turn_deg = 0, forward_m = 0.1 }, { turn_deg = 30, forward_m = 0.1 }, { turn_deg = -30, forward_m = 0.1 }]
/// [robot]
/// preset = "p2dx"
/// [sonar]
/// rays = 5
/// beam_width_deg = 15
/// max_range_m = 5
/// reduction = "nearest"
/// [escape]
/// enabled = false
/// failures = 3
/// within_m = 1.0
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EnvConfig {
    /// The robot (default: the `p2dx` preset).
    pub robot: RobotConfig,
    /// The sonar model.
    pub sonar: SonarConfig,
    /// The discrete action set (default: the paper's three actions).
    pub actions: Vec<Action>,
    /// A reading under this many metres is a failure. Default 0.15.
    pub danger_zone_m: f64,
    /// The safe zone is `danger_zone_m + safe_margin_m`. Default 0.10.
    pub safe_margin_m: f64,
    /// Recovery also needs every front reading above this many metres. Default 0.5.
    pub front_clearance_m: f64,
    /// Rule moves one recovery may take before the robot is placed at a random free pose.
    /// Default 200.
    pub max_recovery_moves: usize,
    /// Distance of a recovery back-off or forward move, metres. Default 0.10.
    pub recovery_back_off_m: f64,
    /// Angle of a recovery turn, degrees. Default 30.
    pub recovery_turn_deg: f64,
    /// The failure-loop escape ([`crate::escape`]; default off).
    pub escape: EscapeConfig,
    /// Simulated seconds one policy step lasts: how far movers get per step
    /// (`speed_mps · step_s`, [`crate::movers`]). Default 0.1 (the log's clock).
    pub step_s: f64,
}

impl Default for EnvConfig {
    fn default() -> Self {
        Self {
            robot: RobotConfig::default(),
            sonar: SonarConfig::default(),
            actions: motion::default_actions(),
            danger_zone_m: 0.15,
            safe_margin_m: 0.10,
            front_clearance_m: 0.5,
            max_recovery_moves: 200,
            recovery_back_off_m: 0.10,
            recovery_turn_deg: 30.0,
            escape: EscapeConfig::default(),
            step_s: 0.1,
        }
    }
}

impl EnvConfig {
    /// The safe zone in metres: `danger_zone_m + safe_margin_m`.
    pub fn safe_zone_m(&self) -> f64 {
        self.danger_zone_m + self.safe_margin_m
    }

    /// Checks every field, naming the first bad one, its value and the limit it breaks.
    pub fn validate(&self) -> Result<()> {
        self.robot.validate()?;
        self.sonar.validate()?;
        motion::validate_actions(&self.actions)?;
        let max = self.sonar.max_range_m;
        check_within("danger_zone_m", self.danger_zone_m, (0.0, Lower::Open), MAX_ZONE_M)?;
        check_within("safe_margin_m", self.safe_margin_m, (0.0, Lower::Closed), MAX_ZONE_M)?;
        if self.safe_zone_m() >= max {
            return Err(SimError::config(
                "safe_margin_m",
                self.safe_margin_m,
                format!(
                    "the safe zone (danger_zone_m + safe_margin_m = {}) must be under sonar.max_range_m = {max}",
                    self.safe_zone_m()
                ),
            ));
        }
        check_clearance("front_clearance_m", self.front_clearance_m, MAX_ZONE_M, max)?;
        check_count("max_recovery_moves", self.max_recovery_moves, 1, MAX_RECOVERY_MOVES)?;
        check_within(
            "recovery_back_off_m",
            self.recovery_back_off_m,
            (0.0, Lower::Open),
            MAX_RECOVERY_BACK_OFF_M,
        )?;
        check_within("recovery_turn_deg", self.recovery_turn_deg, (0.0, Lower::Open), MAX_RECOVERY_TURN_DEG)?;
        check_within("step_s", self.step_s, (0.0, Lower::Open), MAX_STEP_S)?;
        self.escape.validate(max)
    }
}

/// What one policy step produced.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
#[expect(
    clippy::struct_excessive_bools,
    reason = "independent flags of one step, read one by one by metrics and Python"
)]
pub struct StepOutcome {
    /// −1 on failure, 0 otherwise.
    pub reward: f64,
    /// Bumper or danger zone: the robot must [`Env::recover`] before the next step.
    pub failure: bool,
    /// The motion was stopped by a contact, or a mover ran into the robot (the bumper fired).
    pub bumped: bool,
    /// Some reading is under the danger zone.
    pub danger: bool,
    /// Path length driven by this action, metres.
    pub distance_m: f64,
    /// A mover ran into the robot this step ([`crate::movers`]): a failure, with `bumped` set.
    pub mover_collision: bool,
}

/// Everything about an [`Env`] that changes as it runs — the pose, the RNG (its position in
/// the stream included), the latest readings and rays, the failure and bump awaiting recovery,
/// the escape's odometer and failure history — and nothing that its world and configuration
/// fix. [`Env::state`] takes it, [`Env::set_state`] puts it back: an environment built on the
/// same world and configuration then continues bit for bit as the original would. Serde makes
/// it travel (the Python bindings pickle it); its fields are private, so only an `Env` makes one.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EnvState {
    rng: ChaCha8Rng,
    pose: Pose,
    clearance_m: Option<f64>,
    readings: Vec<f64>,
    sensed_rays: Vec<f64>,
    failed: bool,
    bump: Option<Bump>,
    driven_m: f64,
    escape: EscapeMemory,
    /// The movers' places and random stream (empty for a world without movers).
    #[serde(default)]
    movers: MoversState,
}

/// One robot in one world.
///
/// # Example
/// ```
/// use std::sync::Arc;
/// use sonarq_sim::{Env, EnvConfig, Obstacle, Pose, World};
/// let world = Arc::new(World::new(
///     "room",
///     vec![Obstacle::Wall {
///         points: vec![[0.0, 0.0], [6.0, 0.0], [6.0, 4.0], [0.0, 4.0]],
///         closed: true,
///     }],
///     Some(Pose::new(1.5, 2.0, 0.0)),
/// )?);
/// let mut env = Env::new(world, EnvConfig::default(), 7)?;
/// assert_eq!(env.readings().len(), 8);
/// let mut failures = 0;
/// for t in 0..200 {
///     let outcome = env.step(t % 3)?;
///     if outcome.failure {
///         failures += 1;
///         env.recover()?;
///     }
/// }
/// assert!(failures > 0, "a blind policy hits the walls of a small room");
/// # Ok::<(), sonarq_sim::SimError>(())
/// ```
#[derive(Debug, Clone)]
pub struct Env {
    world: Arc<World>,
    config: EnvConfig,
    robot: Robot,
    sonar: SonarArray,
    rules: RecoveryRules,
    rng: ChaCha8Rng,
    pose: Pose,
    clearance: Option<f64>,
    readings: Vec<f64>,
    scratch: Vec<f64>,
    failed: bool,
    bump: Option<Bump>,
    /// Path length driven by policy actions since the start, metres (the escape's odometer).
    driven_m: f64,
    escape: EscapeMemory,
    /// The world's movers where they are now.
    movers: Movers,
}

impl Env {
    /// An environment on `world` with RNG `ChaCha8Rng::seed_from_u64(seed)`, placed at the
    /// world's start pose (or a seeded random free pose when it has none).
    pub fn new(world: Arc<World>, config: EnvConfig, seed: u64) -> Result<Self> {
        Self::with_rng(world, config, ChaCha8Rng::seed_from_u64(seed))
    }

    /// [`Env::new`] with an explicit RNG (e.g. one stream of a seed, as [`crate::VecEnv`] does).
    pub fn with_rng(world: Arc<World>, config: EnvConfig, rng: ChaCha8Rng) -> Result<Self> {
        config.validate()?;
        let robot = Robot::new(&config.robot)?;
        world.check_start(&robot)?;
        let sonar = SonarArray::new(&robot, &config.sonar)?;
        let rules = RecoveryRules::new(
            &robot,
            config.safe_zone_m(),
            config.front_clearance_m,
            config.danger_zone_m + config.recovery_back_off_m / 2.0,
        );
        let n = robot.num_sonars();
        let movers = Movers::new(world.movers(), &rng);
        check_start_among_movers(&world, &robot, &movers)?;
        let mut env = Self {
            pose: world.start().unwrap_or_default(),
            world,
            config,
            robot,
            sonar,
            rules,
            rng,
            clearance: None,
            readings: vec![0.0; n],
            scratch: vec![0.0; n],
            failed: false,
            bump: None,
            driven_m: 0.0,
            escape: EscapeMemory::default(),
            movers,
        };
        env.reset()?;
        Ok(env)
    }

    /// Re-seeds the RNG with `ChaCha8Rng::seed_from_u64(seed)`, and the movers' stream with the
    /// one derived from it (the pose and the movers' places are left alone).
    pub fn reseed(&mut self, seed: u64) {
        self.rng = ChaCha8Rng::seed_from_u64(seed);
        self.movers.reseed(&self.rng);
    }

    /// The environment's running state (see [`EnvState`]).
    pub fn state(&self) -> EnvState {
        EnvState {
            rng: self.rng.clone(),
            pose: self.pose,
            clearance_m: self.clearance,
            readings: self.readings.clone(),
            sensed_rays: self.sonar.sensed_rays().to_vec(),
            failed: self.failed,
            bump: self.bump,
            driven_m: self.driven_m,
            escape: self.escape.clone(),
            movers: self.movers.state().clone(),
        }
    }

    /// Puts back a state taken by [`Env::state`] from an environment on the same world and
    /// configuration. A state whose readings or rays do not fit this environment's sonar ring,
    /// or whose pose is not finite, is refused ([`SimError::StateMismatch`]) and nothing changes.
    pub fn set_state(&mut self, state: EnvState) -> Result<()> {
        let rays = self.sonar.sensed_rays().len();
        let mismatch = |what: &'static str, expected: usize, got: usize| {
            Err(SimError::StateMismatch { what, expected, got })
        };
        if state.readings.len() != self.readings.len() {
            return mismatch("readings", self.readings.len(), state.readings.len());
        }
        if state.sensed_rays.len() != rays {
            return mismatch("sensed rays", rays, state.sensed_rays.len());
        }
        if !state.pose.is_finite() {
            return Err(SimError::PoseBlocked {
                x: state.pose.x,
                y: state.pose.y,
                theta: state.pose.theta,
                reason: "non-finite value in a restored state".into(),
            });
        }
        if let Err(got) = self.movers.set_state(self.world.movers(), state.movers) {
            return mismatch("movers", self.world.movers().len(), got);
        }
        self.sonar.set_sensed_rays(&state.sensed_rays);
        self.rng = state.rng;
        self.pose = state.pose;
        self.clearance = state.clearance_m;
        self.readings = state.readings;
        self.failed = state.failed;
        self.bump = state.bump;
        self.driven_m = state.driven_m;
        self.escape = state.escape;
        Ok(())
    }

    /// Puts the robot at the world's start pose (or a seeded random free pose when the world
    /// has none), clears the failure state and returns the new readings.
    pub fn reset(&mut self) -> Result<&[f64]> {
        self.movers.reset(self.world.movers());
        self.reset_robot()
    }

    /// [`Env::reset`] for the robot alone (the movers stay where they are).
    pub(crate) fn reset_robot(&mut self) -> Result<&[f64]> {
        match self.world.start() {
            Some(start) => {
                self.place(start);
                Ok(&self.readings)
            }
            None => self.reset_random(),
        }
    }

    /// Puts the robot at a seeded random free pose in the safe zone, clears the failure state
    /// and returns the new readings.
    pub fn reset_random(&mut self) -> Result<&[f64]> {
        let pose = self.random_safe_pose()?;
        self.place(pose);
        Ok(&self.readings)
    }

    /// A random pose of the world's free region whose noiseless readings are in the safe zone.
    fn random_safe_pose(&mut self) -> Result<Pose> {
        let Self { world, robot, sonar, rules, rng, scratch, movers, .. } = self;
        let layer = movers.layer();
        world.random_free_pose_where(rng, robot, RANDOM_POSE_CLEARANCE_M, |p| {
            let clear = layer.is_none_or(|d| {
                d.footprint_clearance_within(robot, p, RANDOM_POSE_CLEARANCE_M) >= RANDOM_POSE_CLEARANCE_M
            });
            clear && {
                sonar.sense_exact_among((world, layer), p, scratch);
                rules.is_safe(scratch)
            }
        })
    }

    fn place(&mut self, pose: Pose) {
        self.pose = pose;
        self.clearance = None;
        self.failed = false;
        self.bump = None;
        self.escape.clear();
        self.sense();
    }

    /// Senses at the pose (again, when the dynamic layer changed around the robot).
    pub(crate) fn sense(&mut self) {
        let around = (&*self.world, self.movers.layer());
        self.sonar.sense_among(around, self.pose, &mut self.rng, &mut self.readings);
    }

    /// Executes action `action`: turn, then drive, both collision-checked; then senses.
    /// A failure (bumper or a reading under the danger zone) gives reward −1 and must be
    /// followed by [`Env::recover`] before the next step.
    pub fn step(&mut self, action: usize) -> Result<StepOutcome> {
        let a = self.checked_action(action)?;
        let hit = !self.movers.is_empty() && self.advance_movers() > 0;
        Ok(self.step_after_movers(a, hit))
    }

    /// The action `action` names, when the env may step (not failed, the index in range).
    pub(crate) fn checked_action(&self, action: usize) -> Result<Action> {
        if self.failed {
            return Err(SimError::NeedsRecovery);
        }
        self.config
            .actions
            .get(action)
            .copied()
            .ok_or(SimError::InvalidAction { action, count: self.config.actions.len() })
    }

    /// The rest of a step once the movers have moved (`hit`: one ran into the robot): runs
    /// action `a` and judges it.
    pub(crate) fn step_after_movers(&mut self, a: Action, hit: bool) -> StepOutcome {
        let mut outcome = self.act((a.turn_deg.to_radians(), a.forward_m));
        if hit {
            outcome =
                StepOutcome { reward: -1.0, failure: true, bumped: true, mover_collision: true, ..outcome };
            self.failed = true;
        }
        self.driven_m += outcome.distance_m;
        outcome
    }

    /// Hands the dynamic layer to a caller (a `MultiEnv`): the env's own movers are dropped,
    /// and from now on the layer holds only the parts [`Env::set_others`] gives it.
    pub(crate) fn hand_over_layer(&mut self) {
        self.movers = Movers::new(&[], &self.rng);
    }

    /// Replaces the parts the caller moves in the dynamic layer; the clearance known at the
    /// pose is lowered to the new layer's.
    pub(crate) fn set_others(&mut self, others: impl IntoIterator<Item = Part>) {
        self.movers.set_others(&[], others);
        self.lower_clearance_to_layer();
    }

    /// Moves every mover one `step_s` along its path, stopping short of the robot; how many
    /// the robot stopped. The clearance known at the pose is lowered to the movers' new one.
    fn advance_movers(&mut self) -> usize {
        let scene = self.world.scene();
        let walls = |core: &[[f64; 2]], r: f64| scene.clearance_within(core, r, 2.0 * MIN_CLEARANCE_M);
        let mut stopped = [0];
        let me = [Obstruction::new(&self.robot, self.pose)];
        self.movers.advance(self.world.movers(), &me, self.config.step_s, walls, &mut stopped);
        self.lower_clearance_to_layer();
        stopped[0]
    }

    /// The known clearance still bounds the static part; the dynamic layer's is measured anew.
    fn lower_clearance_to_layer(&mut self) {
        if let (Some(c), Some(layer)) = (self.clearance, self.movers.layer()) {
            self.clearance = Some(c.min(layer.footprint_clearance_within(&self.robot, self.pose, c)));
        }
    }

    /// Turns then drives (`turn_rad`, `forward_m`; a stopped turn ends the move), senses, and
    /// judges the result: a failure (bumper or a reading under the danger zone) sets the
    /// failure state and the bump the recovery starts from.
    fn act(&mut self, (turn_rad, forward_m): (f64, f64)) -> StepOutcome {
        let moved = self.execute((turn_rad, forward_m), AfterStoppedTurn::Stop);
        let m = moved.motion;
        self.bump = if moved.turn_bumped {
            Some(Bump::Turn { dir: turn_rad.signum() })
        } else {
            moved.drive_bumped.then_some(Bump::Drive { contact_y_m: m.contact_y_m })
        };
        let danger_zone = self.config.danger_zone_m;
        let danger = self.readings.iter().any(|&r| r < danger_zone);
        let failure = m.bumped || danger;
        self.failed = failure;
        StepOutcome {
            reward: if failure { -1.0 } else { 0.0 },
            failure,
            bumped: m.bumped,
            danger,
            distance_m: m.distance_m,
            mover_collision: false,
        }
    }

    /// Runs the recovery rules until the readings are in the safe zone (see
    /// [`crate::recovery`]); after `max_recovery_moves` moves the robot is placed at a seeded
    /// random free pose instead (`external_reset`). Then, when the escape is enabled and this
    /// recovery followed a failure, the failure-loop escape ([`crate::escape`]) may run its
    /// manoeuvre or place the robot at a random free pose (`escape_reset`). Clears the failure
    /// state and ends in the safe zone (or at a random free pose). Safe to call when not failed
    /// (it then only moves the robot if its readings are not safe).
    pub fn recover(&mut self) -> Result<RecoveryOutcome> {
        let failed = self.failed;
        let mut outcome = RecoveryOutcome::default();
        self.run_rules(&mut outcome)?;
        if failed && self.config.escape.enabled && !outcome.external_reset {
            match self.escape.after_failure(&self.config.escape, self.driven_m) {
                Some(Escape::Reset) => {
                    let pose = self.random_safe_pose()?;
                    self.place(pose);
                    outcome.escape_reset = true;
                }
                Some(Escape::Manoeuvre) => {
                    outcome.escaped = true;
                    self.manoeuvre(&mut outcome)?;
                }
                None => {}
            }
        }
        Ok(outcome)
    }

    /// The recovery rules from the current bump and readings, adding their moves (and an
    /// external reset) to `outcome`; clears the failure state.
    fn run_rules(&mut self, outcome: &mut RecoveryOutcome) -> Result<()> {
        let mut state = RecoveryState::after(self.bump.take());
        let mut moves = 0;
        while state.has_forced() || !self.rules.is_safe(&self.readings) {
            if moves >= self.config.max_recovery_moves {
                let pose = self.random_safe_pose()?;
                self.place(pose);
                outcome.moves += moves;
                outcome.external_reset = true;
                return Ok(());
            }
            let mv = self.rules.decide(&self.readings, &mut state);
            let (turn_forward, after) = self.recovery_motion(mv);
            state.record(mv, self.execute(turn_forward, after).motion.bumped);
            moves += 1;
        }
        self.failed = false;
        outcome.moves += moves;
        Ok(())
    }

    /// The escape manoeuvre ([`crate::escape`]): scan, turn to the most open heading, drive
    /// while the front is open; a failing move is recovered and ends it. Ends in the safe zone.
    fn manoeuvre(&mut self, outcome: &mut RecoveryOutcome) -> Result<()> {
        let c = self.config.escape;
        let turn = c.scan_turn_rad();
        let mut scanned = Vec::with_capacity(c.scan_turns);
        for _ in 0..c.scan_turns {
            scanned.push(self.rules.front_min(&self.readings));
            if self.escape_move((turn, 0.0), outcome)? {
                return Ok(());
            }
        }
        let (dir, turns) = escape::turn_to_scanned(escape::most_open(scanned), c.scan_turns);
        for _ in 0..turns {
            if self.escape_move((dir * turn, 0.0), outcome)? {
                return Ok(());
            }
        }
        for _ in 0..c.drive_moves {
            if self.rules.front_min(&self.readings) < c.drive_clearance_m {
                break;
            }
            if self.escape_move((0.0, c.drive_move_m), outcome)? {
                return Ok(());
            }
        }
        self.run_rules(outcome)
    }

    /// One move of the escape manoeuvre, counted in `outcome`; a failure is counted and
    /// recovered by the normal rules. Whether it failed.
    fn escape_move(&mut self, turn_forward: (f64, f64), outcome: &mut RecoveryOutcome) -> Result<bool> {
        let moved = self.act(turn_forward);
        outcome.escape_moves += 1;
        if moved.failure {
            outcome.escape_failures += 1;
            outcome.escape_collisions += usize::from(moved.bumped);
            self.run_rules(outcome)?;
        }
        Ok(moved.failure)
    }

    /// A recovery move as a turn (radians) then drive (metres), with the recovery's turn angle
    /// and back-off distance.
    fn recovery_motion(&self, mv: RecoveryMove) -> ((f64, f64), AfterStoppedTurn) {
        let turn = self.config.recovery_turn_deg.to_radians();
        let d = self.config.recovery_back_off_m;
        match mv {
            RecoveryMove::BackOff => ((0.0, -d), AfterStoppedTurn::Stop),
            RecoveryMove::Turn(dir) => ((dir * turn, 0.0), AfterStoppedTurn::Stop),
            RecoveryMove::Creep => ((0.0, d / 2.0), AfterStoppedTurn::Stop),
            RecoveryMove::Veer(dir) => ((dir * turn / 2.0, d), AfterStoppedTurn::Drive),
        }
    }

    /// Turns then drives (`turn_rad`, `forward_m`) from the current pose ([`motion::turn_then_drive`]),
    /// moves the robot there and senses.
    fn execute(&mut self, turn_forward: (f64, f64), after: AfterStoppedTurn) -> TurnThenDrive {
        let around = Around { world: &self.world, dynamic: self.movers.layer() };
        let moved = motion::turn_then_drive_among(
            around,
            &self.robot,
            self.pose,
            turn_forward,
            self.clearance,
            after,
        );
        self.pose = moved.motion.pose;
        self.clearance = moved.motion.clearance_m;
        self.sense();
        moved
    }

    /// The latest readings, metres, one per sonar (index 0 the leftmost for the presets).
    pub fn readings(&self) -> &[f64] {
        &self.readings
    }

    /// Every ray of the latest readings as the sonars sensed it, metres, sonar-major
    /// ([`Env::num_sonars`] × [`SonarArray::rays_per_sonar`]): the rays actually cast, with the
    /// angle noise the readings had, `f64::INFINITY` for no echo within max range (and for every
    /// ray of a sonar that dropped out), shifted by their sonar's range-noise offset. Reducing
    /// each sonar's rays (∞ read as max range, the cone's reduction, then the clamp to
    /// `[0, max_range_m]`) gives exactly [`Env::readings`]; see [`SonarArray::sensed_rays`] for
    /// the order of the rays and the rule.
    pub fn sensed_rays(&self) -> &[f64] {
        self.sonar.sensed_rays()
    }

    /// The robot's pose.
    pub fn pose(&self) -> Pose {
        self.pose
    }

    /// Moves the robot to `pose` (which must be finite and leave the footprint clear of every
    /// obstacle), clears the failure state and senses.
    pub fn set_pose(&mut self, pose: Pose) -> Result<&[f64]> {
        let blocked =
            |reason: String| SimError::PoseBlocked { x: pose.x, y: pose.y, theta: pose.theta, reason };
        if !pose.is_finite() {
            return Err(blocked("non-finite value".into()));
        }
        let mut clearance = self.world.footprint_clearance(&self.robot, pose);
        if let Some(d) = self.movers.layer() {
            clearance = clearance.min(d.footprint_clearance_within(&self.robot, pose, clearance));
        }
        if clearance < motion::MIN_CLEARANCE_M {
            return Err(blocked(format!(
                "the footprint is {clearance:.4} m from an obstacle (at least {} m needed)",
                motion::MIN_CLEARANCE_M
            )));
        }
        self.place(pose.wrapped());
        self.clearance = Some(clearance);
        Ok(&self.readings)
    }

    /// Whether the last step failed and [`Env::recover`] has not run since.
    pub fn is_failed(&self) -> bool {
        self.failed
    }

    /// The world.
    pub fn world(&self) -> &Arc<World> {
        &self.world
    }

    /// The configuration.
    pub fn config(&self) -> &EnvConfig {
        &self.config
    }

    /// The robot.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// The sonar ring.
    pub fn sonar(&self) -> &SonarArray {
        &self.sonar
    }

    /// Number of actions.
    pub fn num_actions(&self) -> usize {
        self.config.actions.len()
    }

    /// Number of sonars (length of [`Env::readings`]).
    pub fn num_sonars(&self) -> usize {
        self.readings.len()
    }

    /// Whether `readings` are in the recovery's safe zone for this environment.
    pub fn is_safe(&self, readings: &[f64]) -> bool {
        self.rules.is_safe(readings)
    }

    /// Every mover's centre `[x, y]` in metres, in the order of [`World::movers`].
    pub fn mover_positions(&self) -> Vec<[f64; 2]> {
        self.movers.positions().collect()
    }
}

/// Checks that the world's start pose (if any) leaves `robot` clear of the movers at their
/// starts, as [`World::check_start`] does for the static obstacles.
fn check_start_among_movers(world: &World, robot: &Robot, movers: &Movers) -> Result<()> {
    let (Some(start), Some(layer)) = (world.start(), movers.layer()) else {
        return Ok(());
    };
    let clearance = layer.footprint_clearance_within(robot, start, 1.0);
    if clearance > MIN_CLEARANCE_M {
        return Ok(());
    }
    Err(SimError::PoseBlocked {
        x: start.x,
        y: start.y,
        theta: start.theta,
        reason: format!(
            "{}: the start pose leaves the robot {clearance:.4} m from a mover at its start (more than {MIN_CLEARANCE_M} m needed)",
            world.source()
        ),
    })
}
