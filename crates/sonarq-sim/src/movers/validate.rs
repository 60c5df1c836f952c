//! The movers' limits, and the check that every waypoint path keeps its mover clear of the
//! static obstacles; every error names the file, the line, the mover, the field, the value and
//! the limit.

use super::{Mover, MoverMode, MoverShape};
use crate::dynamic::sweep_clearance;
use crate::error::{Result, SimError};
use crate::geom::{MAX_COORD_M, P2};
use crate::narrow::MIN_CLEARANCE_M;

/// Most movers one world may have.
pub const MAX_MOVERS: usize = 256;

/// Most waypoints one mover may have.
pub const MAX_WAYPOINTS: usize = 1024;

/// Largest accepted `speed_mps`, metres per second.
pub const MAX_MOVER_SPEED_MPS: f64 = 10.0;

/// Largest accepted circle radius and box side, metres.
pub const MAX_MOVER_SIZE_M: f64 = 10.0;

/// Most path legs one mover covers in one step (the rest of its distance is dropped).
pub const MAX_LEGS_PER_STEP: usize = 64;

/// A wanderer turns by a uniform random angle within ± this many degrees each step.
pub const WANDER_TURN_DEG: f64 = 30.0;

/// Fresh random headings a wanderer tries in one step when the way ahead is blocked.
pub const WANDER_TRIES: usize = 8;

/// Checks every mover of a world read from `source` (each with its 1-based line, 0 when built
/// in memory): count, shape, speed, waypoints, and that every leg of a waypoint path (and the
/// start of a wanderer) keeps the mover more than [`MIN_CLEARANCE_M`] from every static
/// obstacle, as `clearance(core, radius)` measures a rounded convex core's distance to them.
pub(crate) fn validate(
    movers: &[(Mover, usize)],
    source: &str,
    clearance: impl Fn(&[P2], f64) -> f64,
) -> Result<()> {
    if movers.len() > MAX_MOVERS {
        let line = movers.get(MAX_MOVERS).map_or(0, |(_, line)| *line);
        let message = format!("{} movers; at most {MAX_MOVERS} are allowed", movers.len());
        return Err(SimError::Geometry { file: source.to_owned(), line, message });
    }
    for (i, (mover, line)) in movers.iter().enumerate() {
        let error = |message: String| SimError::Geometry {
            file: source.to_owned(),
            line: *line,
            message: format!("mover {}: {message}", i + 1),
        };
        check_mover(mover).map_err(&error)?;
        check_path(mover, &clearance).map_err(&error)?;
    }
    Ok(())
}

/// `value` as a problem when it is not finite or outside `(low, high]` (`[low, high]` when
/// `closed`).
fn check_range(
    field: &str,
    value: f64,
    (low, closed): (f64, bool),
    high: f64,
) -> std::result::Result<(), String> {
    let above_low = if closed { value >= low } else { value > low };
    if value.is_finite() && above_low && value <= high {
        return Ok(());
    }
    let open = if closed { "[" } else { "(" };
    Err(format!("{field} = {value} is outside {open}{low}, {high}]"))
}

/// The checks that need no world: shape, speed, waypoint count and values, wander's one point.
fn check_mover(m: &Mover) -> std::result::Result<(), String> {
    match m.shape {
        MoverShape::Circle { radius } => {
            check_range("circle.radius", radius, (0.0, false), MAX_MOVER_SIZE_M)?;
        }
        MoverShape::Box { size } => {
            check_range("box.size[0]", size[0], (0.0, false), MAX_MOVER_SIZE_M)?;
            check_range("box.size[1]", size[1], (0.0, false), MAX_MOVER_SIZE_M)?;
        }
    }
    check_range("speed_mps", m.speed_mps, (0.0, true), MAX_MOVER_SPEED_MPS)?;
    let n = m.waypoints.len();
    if n == 0 || n > MAX_WAYPOINTS {
        return Err(format!("waypoints has {n} points; 1 to {MAX_WAYPOINTS} are needed"));
    }
    if m.mode == MoverMode::Wander && n != 1 {
        return Err(format!("waypoints has {n} points; a wanderer takes exactly 1, its start"));
    }
    for (k, p) in m.waypoints.iter().enumerate() {
        for (axis, v) in p.iter().enumerate() {
            let field = format!("waypoints[{k}][{axis}]");
            check_range(&field, *v, (-MAX_COORD_M, true), MAX_COORD_M)?;
        }
    }
    Ok(())
}

/// The clearance of the region `m`'s shape sweeps moving from `a` to `b`, as `clearance`
/// measures it.
pub(crate) fn leg_clearance(m: &Mover, (a, b): (P2, P2), clearance: impl Fn(&[P2], f64) -> f64) -> f64 {
    let (mut ca, mut cb) = ([[0.0; 2]; 4], [[0.0; 2]; 4]);
    let (na, radius) = m.core_at(a, &mut ca);
    let (nb, _) = m.core_at(b, &mut cb);
    sweep_clearance(&ca[..na], &cb[..nb], radius, clearance)
}

/// Every leg of the path clear of the static obstacles.
fn check_path(m: &Mover, clearance: &impl Fn(&[P2], f64) -> f64) -> std::result::Result<(), String> {
    for (a, b) in m.legs() {
        let c = leg_clearance(m, (a, b), clearance);
        if c <= MIN_CLEARANCE_M {
            let leg = if a == b { format!("at {a:?}") } else { format!("from {a:?} to {b:?}") };
            return Err(format!(
                "waypoints: the mover {leg} comes {c:.4} m from a static obstacle (more than {MIN_CLEARANCE_M} m needed)"
            ));
        }
    }
    Ok(())
}
