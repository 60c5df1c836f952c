//! The goal task's rules on hand-made worlds: reach, time-out, drawing, A* and SPL.

use std::sync::Arc;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::*;
use crate::{Obstacle, Pose, World};

/// An 8 x 4 m room, start at (1, 2) facing +x, with named points at (7, 2) and (1, 3.5).
fn room_with_points() -> World {
    World::from_toml_str(
        "name = \"room\"\n[start]\nx = 1\ny = 2\ntheta_deg = 0\n[[wall]]\npoints = [[0, 0], [8, 0], [8, 4], [0, 4]]\nclosed = true\n\
         [[point]]\nname = \"far\"\nx = 7\ny = 2\n[[point]]\nname = \"up\"\nx = 1\ny = 3.5\n",
        "room.toml",
    )
    .expect("valid room")
}

/// A 10 x 6 m room split by a wall from (5, 0) to (5, 4), plus a closed 2 x 2 m box at
/// (7..9, 4..6)-ish whose inside the robot cannot reach.
fn walled_room() -> World {
    World::new(
        "walled",
        vec![
            Obstacle::Wall { points: vec![[0.0, 0.0], [10.0, 0.0], [10.0, 6.0], [0.0, 6.0]], closed: true },
            Obstacle::Wall { points: vec![[5.0, 0.0], [5.0, 4.0]], closed: false },
            Obstacle::Wall { points: vec![[1.0, 4.5], [3.0, 4.5], [3.0, 5.5], [1.0, 5.5]], closed: true },
        ],
        Some(Pose::new(2.0, 2.0, 0.0)),
    )
    .expect("valid walled room")
}

fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

#[test]
fn astar_in_open_space_is_the_straight_line() {
    let w = room_with_points();
    let grid = PathGrid::new(&w, 0.1, 0.25);
    let d = grid.shortest_m([1.0, 2.0], [7.0, 2.0]).expect("reachable");
    assert!((d - 6.0).abs() < 1e-9, "open space: the straight 6 m, got {d}");
}

#[test]
fn astar_goes_around_a_wall_keeping_the_clearance() {
    let w = walled_room();
    let grid = PathGrid::new(&w, 0.1, 0.25);
    let d = grid.shortest_m([2.0, 2.0], [8.0, 2.0]).expect("reachable round the wall's end");
    // Round the tip (5, 4) at 0.25 m: twice hypot(3, 2.25) = 7.5 m, plus the grid's slack.
    assert!(d > 7.45 && d < 7.8, "around the wall: about 7.5 m, got {d}");
    let path = grid.shortest_path([2.0, 2.0], [8.0, 2.0]).expect("reachable");
    assert!(path.iter().any(|p| p[1] > 4.0), "the path passes above the wall's end: {path:?}");
    for p in &path[1..path.len() - 1] {
        assert!(w.point_clearance(p[0], p[1]) >= 0.25 - 1e-9, "waypoint {p:?} keeps the clearance");
    }
    assert!(
        grid.shortest_m([2.0, 2.0], [2.0, 5.0]).is_none(),
        "the inside of the closed box is not reachable"
    );
}

#[test]
fn a_goal_is_reached_within_the_radius_and_the_next_point_follows() {
    let w = room_with_points();
    let config = GoalConfig { source: GoalSource::Points, ..GoalConfig::default() };
    let mut task = GoalTask::new(&w, config, rng(0), Pose::new(1.0, 2.0, 0.0)).unwrap();
    assert_eq!(task.goal(), [7.0, 2.0]);
    assert!((task.goal_shortest_m() - 6.0).abs() < 1e-9);
    assert!(
        task.after_step(Pose::new(6.65, 2.0, 0.0), 0.1, false).unwrap().is_none(),
        "0.35 m away: not yet"
    );
    let done = task.after_step(Pose::new(6.75, 2.0, 0.0), 0.1, true).unwrap().expect("0.25 m away: reached");
    assert_eq!((done.end, done.steps, done.failures), (GoalEnd::Reached, 2, 1));
    assert_eq!(task.goal(), [1.0, 3.5], "the points are taken in order");
    let s = task.stats().summary();
    assert_eq!((s.goals_attempted, s.goals_reached, s.failures_per_goal), (1, 1, 1.0));
}

#[test]
fn a_goal_times_out_when_its_steps_are_spent() {
    let w = room_with_points();
    let config = GoalConfig { source: GoalSource::Points, steps_per_goal: 3, ..GoalConfig::default() };
    let mut task = GoalTask::new(&w, config, rng(0), Pose::new(1.0, 2.0, 0.0)).unwrap();
    let here = Pose::new(1.0, 2.0, 0.0);
    assert!(task.after_step(here, 0.0, false).unwrap().is_none());
    assert!(task.after_step(here, 0.0, false).unwrap().is_none());
    let done = task.after_step(here, 0.0, false).unwrap().expect("third step: time-out");
    assert_eq!(done.end, GoalEnd::TimedOut);
    assert_eq!(task.goal(), [1.0, 3.5], "the next goal is given at once");
    assert_eq!(task.goal_steps(), 0);
    let s = task.stats().summary();
    assert_eq!((s.timeouts, s.goals_reached, s.spl), (1, 0, 0.0));
}

#[test]
fn spl_on_a_hand_made_detour_is_shortest_over_driven() {
    let w = room_with_points();
    let config = GoalConfig { source: GoalSource::Points, ..GoalConfig::default() };
    let mut task = GoalTask::new(&w, config, rng(0), Pose::new(1.0, 2.0, 0.0)).unwrap();
    // 119 steps of 0.1 m wandering, then the step that reaches (7, 2): 12 m for a 6 m path.
    for _ in 0..119 {
        assert!(task.after_step(Pose::new(3.0, 2.0, 0.0), 0.1, false).unwrap().is_none());
    }
    let done = task.after_step(Pose::new(7.0, 2.0, 0.0), 0.1, false).unwrap().expect("reached");
    assert!((done.driven_m - 12.0).abs() < 1e-9, "{done:?}");
    assert!((task.stats().summary().spl - 0.5).abs() < 1e-9, "6 m / 12 m");
    // A recovery's displacement counts as driven, and can reach the goal.
    let goal = task.goal();
    let from = Pose::new(goal[0], goal[1] - 1.0, 0.0);
    let done = task.after_recovery(from, Pose::new(goal[0], goal[1] - 0.2, 0.0)).unwrap().expect("reached");
    assert!((done.driven_m - 0.8).abs() < 1e-9, "{done:?}");
    assert!(
        task.placed(Pose::new(4.0, 2.0, 0.0)).unwrap().is_none(),
        "no step spent: given anew, not counted"
    );
    assert!(task.after_step(Pose::new(4.0, 2.0, 0.0), 0.1, false).unwrap().is_none());
    let abandoned = task.placed(Pose::new(4.0, 2.0, 0.0)).unwrap().expect("a step was spent on it");
    assert_eq!(abandoned.end, GoalEnd::Abandoned);
    assert_eq!(task.stats().summary().goals_attempted, 3);
}

#[test]
fn drawn_goals_are_seeded_far_enough_and_reachable() {
    let w = Arc::new(walled_room());
    let config = GoalConfig { min_distance_m: 3.0, ..GoalConfig::default() };
    let draws = |seed: u64| {
        let mut task = GoalTask::new(&w, config, rng(seed), Pose::new(2.0, 2.0, 0.0)).unwrap();
        let mut goals = Vec::new();
        for _ in 0..100 {
            let g = task.goal();
            goals.push(g);
            let from = Pose::new(2.0, 2.0, 0.0);
            assert!((g[0] - 2.0).hypot(g[1] - 2.0) >= 3.0, "{g:?} is at least min_distance_m away");
            assert!(
                !(1.0..=3.0).contains(&g[0]) || !(4.5..=5.5).contains(&g[1]),
                "{g:?} is not inside the box"
            );
            assert!(w.point_clearance(g[0], g[1]) >= 0.25, "{g:?} keeps the clearance");
            assert!(task.goal_shortest_m() >= 3.0, "a path at least as long as the straight line");
            assert!(task.placed(from).unwrap().is_none(), "no step spent: a fresh draw");
        }
        goals
    };
    let a = draws(5);
    assert_eq!(a, draws(5), "one seed, one sequence of goals");
    assert_ne!(a, draws(6), "another seed, other goals");
    assert!(a.iter().any(|g| g[0] > 5.0) && a.iter().any(|g| g[0] < 5.0), "goals on both sides of the wall");
}

#[test]
fn worlds_without_points_refuse_the_points_source_and_auto_draws() {
    let w = walled_room();
    let config = GoalConfig { source: GoalSource::Points, ..GoalConfig::default() };
    let msg = GoalTask::new(&w, config, rng(0), Pose::new(2.0, 2.0, 0.0)).unwrap_err().to_string();
    assert!(msg.contains("source") && msg.contains("no named points"), "{msg}");
    let far = GoalConfig { min_distance_m: 50.0, ..GoalConfig::default() };
    let msg = GoalTask::new(&w, far, rng(0), Pose::new(2.0, 2.0, 0.0)).unwrap_err().to_string();
    assert!(msg.contains("min_distance_m = 50"), "{msg}");
    GoalTask::new(&w, GoalConfig::default(), rng(0), Pose::new(2.0, 2.0, 0.0)).expect("auto draws");
}

#[test]
fn planned_guidance_points_round_the_wall_and_at_the_goal_once_in_sight() {
    let w = walled_room();
    let planned = GoalConfig { guidance: Guidance::Planned, ..GoalConfig::default() };
    // Goal (8, 2) behind the wall from (2, 2): straight ahead, but the path leaves over (5, 4).
    let grid = Arc::new(PathGrid::new(&w, planned.path_cell_m, planned.clearance_m));
    let field = grid.distance_field([8.0, 2.0]).expect("goal on the grid");
    let carrot = grid.carrot(&field, [2.0, 2.0], [8.0, 2.0], planned.lookahead_m).expect("a path");
    let walked = (carrot[0] - 2.05).hypot(carrot[1] - 2.05);
    assert!(carrot[1] > 2.05 && walked > 0.5 && walked <= 1.0 + 1e-9, "up and toward the tip: {carrot:?}");

    let world = World::from_toml_str(
        "name = \"walled\"\n[[wall]]\npoints = [[0, 0], [10, 0], [10, 6], [0, 6]]\nclosed = true\n\
         [[wall]]\npoints = [[5, 0], [5, 4]]\n[[point]]\nname = \"behind\"\nx = 8\ny = 2\n",
        "walled.toml",
    )
    .expect("valid");
    let start = Pose::new(2.0, 2.0, 0.0);
    let config = GoalConfig { source: GoalSource::Points, ..planned };
    let mut task = GoalTask::new(&world, config, rng(0), start).expect("task");
    let r = task.sense(start);
    assert!(r.bearing_rad > 0.1, "planned: turn left, up round the wall's end, got {r:?}");
    let d = task.path_distance_m(start).expect("reachable");
    assert!((r.distance_m - d).abs() < 1e-12 && d > 7.0, "planned distance is the path's: {r:?}");
    let direct = GoalConfig { guidance: Guidance::Direct, ..config };
    let mut plain = GoalTask::new(&world, direct, rng(0), start).expect("task");
    let r = plain.sense(start);
    assert!(r.bearing_rad.abs() < 1e-12 && (r.distance_m - 6.0).abs() < 1e-12, "direct: {r:?}");
    // Without inflation the guidance descends the plain distance field.
    let mut flat =
        GoalTask::new(&world, GoalConfig { inflation_m: 0.0, ..config }, rng(0), start).expect("task");
    let field = flat.grid().distance_field([8.0, 2.0]).expect("field");
    let carrot = flat.grid().carrot(&field, [2.0, 2.0], [8.0, 2.0], config.lookahead_m).expect("a path");
    let toward = GoalReading::exact(start, carrot).bearing_rad;
    assert!(
        (flat.sense(start).bearing_rad - toward).abs() < 1e-12,
        "no inflation: the distance field's carrot"
    );
    // Past the wall, with the goal in clear sight, planned guidance senses the goal itself.
    let past = Pose::new(6.5, 3.0, 0.0);
    let (p, q) = (task.sense(past), plain.sense(past));
    assert!((p.bearing_rad - q.bearing_rad).abs() < 1e-12, "in sight: {p:?} vs {q:?}");
}

#[test]
fn the_inflated_field_keeps_the_carrot_in_the_middle_of_a_corridor() {
    // A 2 m wide corridor that turns a corner: (0..8, 0..2) then up (6..8, 2..8).
    let w = World::new(
        "corner",
        vec![Obstacle::Wall {
            points: vec![[0.0, 0.0], [8.0, 0.0], [8.0, 8.0], [6.0, 8.0], [6.0, 2.0], [0.0, 2.0]],
            closed: true,
        }],
        Some(Pose::new(1.0, 1.0, 0.0)),
    )
    .expect("valid corner");
    let grid = PathGrid::new(&w, 0.1, 0.35);
    let (from, to) = ([4.0, 1.0], [7.0, 7.0]);
    let shortest = grid.distance_field(to).expect("field");
    let inflated = grid.inflated_field(to, 1.0).expect("field");
    let hug = grid.carrot(&shortest, from, to, 1.5).expect("path");
    let mid = grid.carrot(&inflated, from, to, 1.5).expect("path");
    // The shortest path cuts toward the inner corner (6, 2); the inflated one stays nearer y = 1.
    assert!(hug[1] > mid[1] + 0.1, "shortest {hug:?} hugs the inner wall more than inflated {mid:?}");
    assert!(w.point_clearance(mid[0], mid[1]) > w.point_clearance(hug[0], hug[1]), "{mid:?} vs {hug:?}");
    assert_eq!(grid.inflated_field(to, 0.0), Some(shortest), "no inflation: the distance field");
}
