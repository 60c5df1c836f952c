//! The rule-based arbitration of [`Coordination::Arbitrated`](super::Coordination): which
//! behaviour acts, and the goal-seeking rule's action.

use sonarq_sim::{Action, SonarMount};

/// The indices of the sonars whose heading is within ±`front_deg` of straight ahead.
pub fn front_sonars(mounts: &[SonarMount], front_deg: f64) -> Vec<usize> {
    (0..mounts.len()).filter(|&i| mounts[i].heading_deg.abs() <= front_deg).collect()
}

/// Whether the avoider should act: some reading of `front` is under `below_m`.
pub fn must_avoid(readings: &[f64], front: &[usize], below_m: f64) -> bool {
    front.iter().any(|&i| readings.get(i).is_some_and(|&r| r < below_m))
}

/// The goal-seeking rule: the action whose turn is nearest the goal's bearing (radians, left
/// positive), among those that drive forward (any action when none does); ties go to the
/// lower index. `None` for an empty action set.
pub fn toward(actions: &[Action], bearing_rad: f64) -> Option<usize> {
    let bearing_deg = bearing_rad.to_degrees();
    let forward = actions.iter().any(|a| a.forward_m > 0.0);
    (0..actions.len()).filter(|&i| !forward || actions[i].forward_m > 0.0).min_by(|&a, &b| {
        (actions[a].turn_deg - bearing_deg).abs().total_cmp(&(actions[b].turn_deg - bearing_deg).abs())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rule_turns_toward_the_goal_and_the_front_decides_who_acts() {
        let actions = sonarq_sim::default_actions();
        let turns: Vec<f64> = actions.iter().map(|a| a.turn_deg).collect();
        let pick = |deg: f64| turns[toward(&actions, deg.to_radians()).expect("actions")];
        assert_eq!(pick(5.0), 0.0, "nearly ahead: straight");
        assert_eq!(pick(80.0), 30.0, "far left: turn left");
        assert_eq!(pick(-170.0), -30.0, "behind on the right: turn right");
        let mounts = [
            SonarMount::new(0.0, 0.0, 90.0),
            SonarMount::new(0.0, 0.0, 10.0),
            SonarMount::new(0.0, 0.0, 180.0),
        ];
        let front = front_sonars(&mounts, 60.0);
        assert_eq!(front, vec![1]);
        assert!(must_avoid(&[0.1, 0.5, 0.1], &front, 0.6));
        assert!(!must_avoid(&[0.1, 0.7, 0.1], &front, 0.6), "only front readings count");
    }
}
