//! Map building in a run (`[map] enabled`, `train --map`): `sonarq-map`'s [`Mapper`] fed from
//! the simulator after a policy step or recovery that moved the robot `map.linear_update_m` or
//! turned it `map.angular_update_deg` since the last update, and after every placement; scored
//! against the world's true geometry.
//!
//! The mapper sees what the agent sensed: [`Env::readings`] (noise and dropouts included; a
//! reading at the sonar's maximum range is "no echo") from the sonar ring of [`sonar_beams`],
//! at the robot's true pose, or — when any `map.odometry` coefficient is non-zero — at the pose
//! dead reckoning believes ([`Odometry`], its own random stream [`ODOMETRY_STREAM`], so that
//! the run's other numbers do not change). Only the first world of a multi-world run is mapped
//! (as only it is logged to `run.mcap`); every placement there (a return from another world, a
//! `worlds.restart_every` restart) resets the dead reckoning to the true pose, as a robot told
//! where it was put.

use serde::Serialize;
use sonarq_map::{GridSpec, MapMetrics, Mapper, Odometry, SonarBeam, Truth};
use sonarq_sim::{ChaCha8Rng, Env, Pose, World, env_rng};

use crate::config::RunConfig;
use crate::error::Result;

/// The random stream (of the run's seed) the odometry noise draws from: one no world's
/// simulator (streams 1, 2, ...) or the agent (stream 0) uses.
pub const ODOMETRY_STREAM: usize = usize::MAX;

/// The sonar ring of `env` as the mapper's beams: each mount's offset and heading with the
/// configured cone width and maximum range.
pub fn sonar_beams(env: &Env) -> Vec<SonarBeam> {
    let sonar = env.sonar();
    let (width_deg, max_m) = (sonar.config().beam_width_deg, sonar.max_range_m());
    env.robot()
        .sonars()
        .iter()
        .map(|m| SonarBeam::from_degrees(m.x_m, m.y_m, m.heading_deg, width_deg, max_m))
        .collect()
}

/// The area a map of `world` covers before `map.margin_m`: its obstacles' bounding box,
/// `[min_x, min_y, max_x, max_y]` in metres.
pub fn world_bounds(world: &World) -> [f64; 4] {
    let b = world.bounds();
    [b.min_x, b.min_y, b.max_x, b.max_y]
}

/// `world`'s truth on `grid`: the cells its outline passes through, and as free space what a
/// flood from the centres of its reachable coverage cells ([`World::free_grid`]) reaches
/// without crossing them ([`Truth::from_reachable`]) — the part of the world the robot can be
/// in, at the map's resolution.
pub fn world_truth(world: &World, grid: &GridSpec) -> Result<Truth> {
    let free = world.free_grid();
    let seeds: Vec<[f64; 2]> = free
        .region_cells()
        .iter()
        .map(|&i| {
            let (x, y) = free.cell_center(i);
            [x, y]
        })
        .collect();
    Ok(Truth::from_reachable(grid, world.segments(), &seeds)?)
}

/// `mapper` scored against `world`'s true geometry ([`world_truth`]).
pub fn world_metrics(mapper: &Mapper, world: &World) -> Result<MapMetrics> {
    Ok(mapper.metrics(&world_truth(world, mapper.grid())?)?)
}

/// `summary.json`'s `map`: what was mapped, and how well.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MapSummary {
    /// The mapped world's name (a run's first).
    pub world: String,
    /// Cell side, metres.
    pub resolution_m: f64,
    /// Cells along x.
    pub width_cells: usize,
    /// Cells along y.
    pub height_cells: usize,
    /// Sets of readings added (after each policy step or recovery in the mapped world that moved
    /// the robot far enough since the last, and one per placement there).
    pub updates: u64,
    /// Whether the map was built at dead-reckoned poses (`map.odometry` not all zero) rather
    /// than the true ones.
    pub odometry_noise: bool,
    /// The map scored against the world's true geometry ([`world_truth`]).
    #[serde(flatten)]
    pub metrics: MapMetrics,
}

/// What a run's mapping produced: the map and its summary.
#[derive(Debug, Clone)]
pub struct MapOutcome {
    /// The map of the run's first world.
    pub mapper: Mapper,
    /// Its figures.
    pub summary: MapSummary,
}

/// A window's map figures (one `metrics.csv` row's `map_*` columns): NaN where
/// [`MapMetrics`] has none (nothing mapped occupied yet, say).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MapWindow {
    /// Mapped-occupied cells within one cell of a true wall, as a share of them.
    pub map_occupied_precision: f64,
    /// True wall cells within one cell of a mapped-occupied one, as a share of them.
    pub map_occupied_recall: f64,
    /// The share of the reachable free space the map knows.
    pub map_explored_free_fraction: f64,
}

impl From<&MapMetrics> for MapWindow {
    fn from(m: &MapMetrics) -> Self {
        let or_nan = |v: Option<f64>| v.unwrap_or(f64::NAN);
        Self {
            map_occupied_precision: or_nan(m.occupied_precision),
            map_occupied_recall: or_nan(m.occupied_recall),
            map_explored_free_fraction: or_nan(m.explored_free_fraction),
        }
    }
}

/// A pose as the mapper takes it.
fn pose_array(p: Pose) -> [f64; 3] {
    [p.x, p.y, p.theta]
}

/// The map a run builds of its first world, if mapping is on.
pub(crate) struct RunMap(Option<Building>);

/// A map being built.
struct Building {
    mapper: Mapper,
    /// The mapped world's truth on the map's grid, and its name.
    truth: Truth,
    world: String,
    beams: Vec<SonarBeam>,
    /// Dead reckoning and its random stream, when the odometry noise is not zero.
    odometry: Option<(Odometry, ChaCha8Rng)>,
    /// The pose of the last update (as mapped).
    last_update: [f64; 3],
}

impl Building {
    /// The pose the map is built at: the true one, or dead reckoning's after one more motion.
    fn believed(&mut self, env: &Env) -> [f64; 3] {
        let truth = pose_array(env.pose());
        match &mut self.odometry {
            Some((odometry, rng)) => odometry.step(truth, rng),
            None => truth,
        }
    }

    /// Whether the robot at `pose` has moved `map.linear_update_m` or turned
    /// `map.angular_update_deg` since the last update.
    fn due(&self, pose: [f64; 3]) -> bool {
        let [x, y, theta] = self.last_update;
        let config = self.mapper.config();
        // (atan2, not `sonarq_sim::wrap_angle`: two 30° turns land exactly on 60°, where the two
        // differ by an ulp: the default corridor run would make 34,428 updates, not 35,571.)
        let turned = (pose[2] - theta).sin().atan2((pose[2] - theta).cos()).abs();
        (pose[0] - x).hypot(pose[1] - y) >= config.linear_update_m
            || turned >= config.angular_update_deg.to_radians()
    }

    /// Adds the readings `env` sensed at `pose` (as mapped).
    fn update(&mut self, pose: [f64; 3], env: &Env) -> Result<()> {
        self.last_update = pose;
        Ok(self.mapper.update(pose, &self.beams, env.readings())?)
    }
}

impl RunMap {
    /// The map of the world `env` is in (the run's first), with its first readings; nothing
    /// unless `config.map.enabled`.
    pub(crate) fn open(config: &RunConfig, env: &Env) -> Result<Self> {
        if !config.map.enabled {
            return Ok(Self(None));
        }
        let noise = config.map.odometry;
        let odometry = (!noise.is_zero())
            .then(|| (Odometry::new(noise, pose_array(env.pose())), env_rng(config.seed, ODOMETRY_STREAM)));
        let world = env.world();
        let mapper = Mapper::new(config.map.clone(), world_bounds(world))?;
        let truth = world_truth(world, mapper.grid())?;
        let building = Building {
            mapper,
            truth,
            world: world.name().to_owned(),
            beams: sonar_beams(env),
            odometry,
            last_update: pose_array(env.pose()),
        };
        let mut map = Self(Some(building));
        map.placed(0, env)?;
        Ok(map)
    }

    /// After the robot moved in world `world` (a policy step, a recovery): the dead reckoning
    /// follows, and once the robot has moved or turned enough since the last update the
    /// readings `env` sensed at its new pose are added. Other worlds than the first are not
    /// mapped.
    pub(crate) fn observe(&mut self, world: usize, env: &Env) -> Result<()> {
        let Some(b) = self.0.as_mut().filter(|_| world == 0) else { return Ok(()) };
        let pose = b.believed(env);
        if b.due(pose) { b.update(pose, env) } else { Ok(()) }
    }

    /// After the robot was placed in world `world` (not driven there): the dead reckoning
    /// restarts at the true pose, and the readings there are added.
    pub(crate) fn placed(&mut self, world: usize, env: &Env) -> Result<()> {
        let Some(b) = self.0.as_mut().filter(|_| world == 0) else { return Ok(()) };
        let truth = pose_array(env.pose());
        if let Some((odometry, _)) = b.odometry.as_mut() {
            odometry.reset(truth);
        }
        b.update(truth, env)
    }

    /// The map's figures now, for a window's row, if mapping is on.
    pub(crate) fn window(&self) -> Result<Option<MapWindow>> {
        let Some(b) = self.0.as_ref() else { return Ok(None) };
        Ok(Some(MapWindow::from(&b.mapper.metrics(&b.truth)?)))
    }

    /// The map's grid and its cells as ROS `OccupancyGrid` values (−1 unknown, 0 free, 100
    /// occupied), if mapping is on.
    pub(crate) fn occupancy(&self) -> Option<(GridSpec, Vec<i8>)> {
        let b = self.0.as_ref()?;
        Some((*b.mapper.grid(), b.mapper.trinary().iter().map(|c| c.ros_value()).collect()))
    }

    /// The finished map and its figures, if mapping was on.
    pub(crate) fn finish(self) -> Result<Option<MapOutcome>> {
        let Some(b) = self.0 else { return Ok(None) };
        let grid = *b.mapper.grid();
        let summary = MapSummary {
            world: b.world,
            resolution_m: grid.resolution_m(),
            width_cells: grid.width(),
            height_cells: grid.height(),
            updates: b.mapper.updates(),
            odometry_noise: b.odometry.is_some(),
            metrics: b.mapper.metrics(&b.truth)?,
        };
        Ok(Some(MapOutcome { mapper: b.mapper, summary }))
    }
}

#[cfg(test)]
mod tests {
    use std::sync::atomic::AtomicBool;

    use sonarq_learn::Learner;

    use super::*;
    use crate::run::{Mode, RunOutcome, run};
    use crate::worlds::LoadedWorld;

    fn train(worlds: &[&str], steps: u64, edit: impl FnOnce(&mut RunConfig)) -> RunOutcome {
        let worlds: Vec<_> =
            worlds.iter().map(|w| LoadedWorld::resolve(w).expect("a shipped world").world).collect();
        let mut config = RunConfig { steps, ..RunConfig::default() };
        config.record.every = 0;
        edit(&mut config);
        let agent = sonarq_learn::Agent::new(config.agent.clone(), config.seed).expect("valid agent");
        let config = config.validate().expect("valid config");
        run(&worlds, &config, agent, Mode::Train, None, &AtomicBool::new(false), &mut |_| {})
            .expect("the run succeeds")
    }

    fn figures(outcome: &RunOutcome) -> &MapSummary {
        &outcome.map.as_ref().expect("mapping was on").summary
    }

    #[test]
    fn mapping_changes_no_other_number_of_the_run() {
        let plain = train(&["corridor"], 3000, |_| {});
        let mapped = train(&["corridor"], 3000, |c| c.map.enabled = true);
        let noisy = train(&["corridor"], 3000, |c| {
            c.map.enabled = true;
            c.map.odometry.trans_per_m = 0.05;
        });
        assert!(plain.map.is_none(), "no map unless enabled");
        for other in [&mapped, &noisy] {
            assert_eq!(other.total, plain.total, "the run's figures");
            assert_eq!(other.trajectory, plain.trajectory, "the run's path");
            assert_eq!(other.agent.q_row(0), plain.agent.q_row(0), "the agent");
        }
    }

    #[test]
    fn a_corridor_run_maps_its_walls_precisely_and_explores_it() {
        let outcome = train(&["corridor"], 20_000, |c| c.map.enabled = true);
        let m = &figures(&outcome).metrics;
        let (p, r, e) = (m.occupied_precision, m.occupied_recall, m.explored_free_fraction);
        assert!(p.is_some_and(|p| p >= 0.8), "precision {p:?}: {m:?}");
        assert!(r.is_some_and(|r| r >= 0.7), "recall {r:?}: {m:?}");
        assert!(e.is_some_and(|e| e >= 0.5), "explored {e:?}: {m:?}");
    }

    #[test]
    fn odometry_noise_maps_at_the_believed_pose_and_blurs_the_map() {
        let exact = train(&["corridor"], 5000, |c| c.map.enabled = true);
        let noisy = train(&["corridor"], 5000, |c| {
            c.map.enabled = true;
            c.map.odometry.trans_per_m = 0.05;
            c.map.odometry.rot_per_m = 0.05;
        });
        let (a, b) = (figures(&exact), figures(&noisy));
        assert!(b.odometry_noise && !a.odometry_noise);
        let precision = |s: &MapSummary| s.metrics.occupied_precision.expect("walls were mapped");
        assert!(precision(b) < precision(a), "drift smears the walls: {} vs {}", precision(b), precision(a));
        let again = train(&["corridor"], 5000, |c| {
            c.map.enabled = true;
            c.map.odometry.trans_per_m = 0.05;
            c.map.odometry.rot_per_m = 0.05;
        });
        assert_eq!(figures(&again), b, "the noise is seeded");
    }

    #[test]
    fn only_the_first_world_is_mapped() {
        // World 0 for steps [0, 1000) and [2000, 3000), world 1 in between.
        let outcome = train(&["corridor", "ring"], 3000, |c| {
            c.map.enabled = true;
            (c.map.linear_update_m, c.map.angular_update_deg) = (0.0, 0.0);
            c.worlds.switch_every = 1000;
        });
        let first = &outcome.per_world[0];
        let s = figures(&outcome);
        assert_eq!(s.world, "corridor loop");
        // The first readings, every step and recovery there, and the return at step 2000.
        assert_eq!(s.updates, 1 + first.steps + first.failures + 1, "{s:?} {first:?}");
        assert_eq!(first.steps, 2000);
    }

    #[test]
    fn updates_wait_for_enough_motion_but_never_skip_a_placement() {
        let every = train(&["corridor"], 2000, |c| {
            c.map.enabled = true;
            (c.map.linear_update_m, c.map.angular_update_deg) = (0.0, 0.0);
        });
        let default = train(&["corridor"], 2000, |c| c.map.enabled = true);
        let never = train(&["corridor"], 2000, |c| {
            c.map.enabled = true;
            (c.map.linear_update_m, c.map.angular_update_deg) = (100.0, 360.0);
        });
        let restarts = train(&["corridor"], 2000, |c| {
            c.map.enabled = true;
            (c.map.linear_update_m, c.map.angular_update_deg) = (100.0, 360.0);
            c.worlds.restart_every = 500;
        });
        let (all, some) = (figures(&every).updates, figures(&default).updates);
        assert_eq!(all, 1 + every.total.steps + every.total.failures);
        assert!(some < all && some >= 2000 / 4, "{some} of {all}");
        assert_eq!(figures(&never).updates, 1, "only the first readings: nothing moves 100 m");
        assert_eq!(
            figures(&restarts).updates,
            5,
            "the first readings and the restarts after steps 500, 1000, 1500, 2000"
        );
    }

    #[test]
    fn every_window_carries_the_maps_figures_into_metrics_csv() {
        let plain = train(&["corridor"], 3000, |c| c.window = 1000);
        let mapped = train(&["corridor"], 3000, |c| {
            c.window = 1000;
            c.map.enabled = true;
        });
        assert!(plain.windows.iter().all(|w| w.map.is_none()));
        let header =
            |o: &RunOutcome| crate::outputs::metrics_csv(&o.windows).lines().next().unwrap_or("").to_owned();
        assert!(!header(&plain).contains("map_"), "{}", header(&plain));
        assert!(
            header(&mapped)
                .ends_with(",map_occupied_precision,map_occupied_recall,map_explored_free_fraction")
        );
        let explored: Vec<f64> = mapped
            .windows
            .iter()
            .map(|w| w.map.expect("a mapped window").map_explored_free_fraction)
            .collect();
        assert_eq!(explored.len(), 3);
        assert!(explored[0] > 0.0 && explored.windows(2).all(|p| p[1] >= p[0] - 0.05), "{explored:?}");
        let last = figures(&mapped).metrics.explored_free_fraction;
        assert_eq!(Some(explored[2]), last, "the last window's figures are the summary's");
        let row = crate::outputs::metrics_csv(&mapped.windows).lines().nth(1).unwrap_or("").to_owned();
        assert_eq!(row.split(',').count(), crate::outputs::METRICS_COLUMNS.len() + 3, "{row}");
    }

    #[test]
    fn the_truth_of_a_shipped_world_is_its_corridor() {
        let world = LoadedWorld::resolve("corridor").expect("shipped").world;
        let grid = GridSpec::covering(world_bounds(&world), 0.05, 0.5).expect("grid");
        let truth = world_truth(&world, &grid).expect("truth");
        // The loop is 1.5 m wide along its centre line of about 62 m: about 93 m², less the
        // wall cells, at 400 cells per m².
        let area_m2 = truth.free_cells() as f64 / 400.0;
        assert!((100.0..125.0).contains(&area_m2), "{area_m2} m² free");
        let [x, y] = [10.0, 10.0];
        assert!(!truth.free()[grid.cell_of(x, y).expect("on the map")], "the island is not free");
    }
}
