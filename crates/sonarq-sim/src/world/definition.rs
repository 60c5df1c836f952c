//! [`WorldDef`]: a world by value — what it was built from, not the colliders built from it —
//! so that a world can travel (a pickle, another process) and be rebuilt bit for bit.

use serde::{Deserialize, Serialize};

use super::{NamedPoint, Obstacle, RayOutline, World, WorldSpec};
use crate::error::Result;
use crate::movers::Mover;
use crate::pose::Pose;

/// Everything a [`World`] is built from: name, source label, start pose (with the line it was
/// read from), obstacles, named points, a grid map's merged-box outlines and the movers. Serde makes it
/// travel; [`World::from_definition`] rebuilds the same world (the same colliders, ray sets and
/// free grid, so every query answers bit for bit as the original's). The lines of the obstacles
/// are not kept: a world that was built once has no geometry errors left to report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WorldDef {
    name: String,
    source: String,
    start: Option<(Pose, usize)>,
    obstacles: Vec<Obstacle>,
    points: Vec<NamedPoint>,
    outlines: Vec<RayOutline>,
    /// Moving obstacles with their lines (absent in definitions from before movers).
    #[serde(default)]
    movers: Vec<(Mover, usize)>,
}

impl World {
    /// The world's definition ([`WorldDef`]).
    pub fn definition(&self) -> WorldDef {
        WorldDef {
            name: self.name.clone(),
            source: self.source.clone(),
            start: self.start.map(|p| (p, self.start_line)),
            obstacles: self.obstacles.clone(),
            points: self.points.clone(),
            outlines: self.outlines.clone(),
            movers: self.movers.iter().cloned().zip(self.mover_lines.iter().copied()).collect(),
        }
    }

    /// Rebuilds a world from its definition, validating it as a file loader would (a
    /// definition that did not come from [`World::definition`] may be refused).
    pub fn from_definition(def: WorldDef) -> Result<Self> {
        let WorldDef { name, source, start, obstacles, points, outlines, movers } = def;
        Self::from_spec(WorldSpec {
            name,
            source,
            start,
            obstacles: obstacles.into_iter().map(|o| (o, 0)).collect(),
            points: points.into_iter().map(|p| (p, 0)).collect(),
            outlines,
            movers,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_rebuilt_grid_map_answers_every_ray_as_the_original() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/room.yaml");
        let world = World::load(path).expect("the test grid map loads");
        let def = world.definition();
        assert!(!def.outlines.is_empty(), "a grid map has merged-box outlines");
        let json = serde_json::to_string(&def).expect("serialises");
        let back = World::from_definition(serde_json::from_str(&json).expect("parses")).expect("rebuilds");
        assert_eq!(back.definition(), def);
        assert_eq!(back.segments(), world.segments());
        for k in 0..64 {
            let a = f64::from(k) * std::f64::consts::TAU / 64.0;
            let (o, d) = ([1.2, 1.3], [a.cos(), a.sin()]);
            let (x, y) = (world.cast_ray(o, d, 10.0), back.cast_ray(o, d, 10.0));
            assert_eq!(x.map(f64::to_bits), y.map(f64::to_bits), "ray {k}");
        }
    }
}
