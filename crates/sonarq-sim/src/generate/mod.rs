//! Generated worlds: deterministic mazes, rooms, halls and corridor networks drawn from a seed.
//!
//! One seed gives the same world bit for bit on every machine: every random choice comes from a
//! `ChaCha8Rng` seeded with it (integers drawn as `u32`, so no `usize` width leaks in). Every
//! generated world is closed (solid walls all round, checked again when it is built, like any
//! imported world), connected (passages follow a spanning tree of a lattice; furniture keeps
//! 1 m gaps) and starts where the robot is free.
//!
//! | module | job |
//! |---|---|
//! | `params` | [`GenParams`], [`ParamDef`]: each kind's keys, defaults and limits, their validation |
//! | `lattice` | the recursive-backtracker spanning tree of a lattice and extra links |
//! | `raster` | free space as a union of rectangles, and the solid boxes around it |
//! | `maze`, `rooms`, `hall`, `network` | one kind each: its parameter table and layout |
//!
//! A spec names a world as text: `gen:<kind>:<seed>` with optional `:key=value` parameters
//! (`gen:maze:3`, `gen:maze:3:width=1.4:cols=8`), and a family of seeds as
//! `gen:<kind>:<a>..<b>` (seeds `a` to `b − 1`) or `gen:<kind>:<a>..=<b>`.

mod hall;
mod lattice;
mod maze;
mod network;
mod params;
mod raster;
mod rooms;

use std::fmt;
use std::str::FromStr;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

pub use params::{GenParams, ParamDef};

use crate::error::{Result, SimError};
use crate::world::{World, WorldSpec};

/// Most worlds one family spec (`gen:<kind>:<a>..<b>`) may expand to.
pub const MAX_FAMILY: u64 = 1_000;

/// The prefix every generated-world spec starts with.
pub const GEN_PREFIX: &str = "gen:";

/// A kind of generated world.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum GenKind {
    /// A perfect maze (recursive backtracker): corridors of one width, many dead ends.
    Maze,
    /// A grid of rooms joined by doorways, with boxes of furniture.
    Rooms,
    /// One large hall with scattered pillars and boxes.
    Hall,
    /// A network of corridors on a lattice with some links left out.
    Network,
}

/// A kind's layout function: parameter values in table order, the seeded RNG, the world's label.
type LayoutFn = fn(&[f64], &mut ChaCha8Rng, &str) -> Result<raster::Layout>;

impl GenKind {
    /// Every kind, in the order help texts list them.
    pub const ALL: [GenKind; 4] = [GenKind::Maze, GenKind::Rooms, GenKind::Hall, GenKind::Network];

    /// The kind's name in a spec (`maze`, `rooms`, `hall`, `network`).
    pub fn name(self) -> &'static str {
        match self {
            GenKind::Maze => "maze",
            GenKind::Rooms => "rooms",
            GenKind::Hall => "hall",
            GenKind::Network => "network",
        }
    }

    /// The parameters the kind knows, with their defaults and limits.
    pub fn params(self) -> &'static [ParamDef] {
        match self {
            GenKind::Maze => maze::PARAMS,
            GenKind::Rooms => rooms::PARAMS,
            GenKind::Hall => hall::PARAMS,
            GenKind::Network => network::PARAMS,
        }
    }

    fn layout_fn(self) -> LayoutFn {
        match self {
            GenKind::Maze => maze::layout,
            GenKind::Rooms => rooms::layout,
            GenKind::Hall => hall::layout,
            GenKind::Network => network::layout,
        }
    }

    /// The kinds' names, comma-separated (for help texts and errors).
    pub fn names() -> String {
        Self::ALL.map(GenKind::name).join(", ")
    }
}

impl fmt::Display for GenKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for GenKind {
    type Err = SimError;

    fn from_str(s: &str) -> Result<Self> {
        Self::ALL.into_iter().find(|k| k.name() == s).ok_or_else(|| SimError::GenSpec {
            spec: s.to_owned(),
            message: format!("unknown kind {s:?} of generated world (kinds: {})", Self::names()),
        })
    }
}

/// A generated world named as a value: kind, seed and parameters. Parses from and displays as
/// `gen:<kind>:<seed>[:key=value...]` (parameters sorted by key: the canonical spec).
#[derive(Debug, Clone, PartialEq)]
pub struct GenSpec {
    /// What is generated.
    pub kind: GenKind,
    /// The seed of the generator's `ChaCha8Rng`.
    pub seed: u64,
    /// Parameters (the kind's defaults for keys not given).
    pub params: GenParams,
}

impl GenSpec {
    /// Whether `text` is meant as a generated-world spec (starts with `gen:`).
    pub fn is_spec(text: &str) -> bool {
        text.starts_with(GEN_PREFIX)
    }

    /// Parses a spec of one world or of a family of seeds: `gen:<kind>:<seed>`,
    /// `gen:<kind>:<a>..<b>` (seeds `a..b`, `b` excluded) or `gen:<kind>:<a>..=<b>`, each with
    /// optional `:key=value` parameters. A family holds 1 to [`MAX_FAMILY`] worlds.
    pub fn parse_family(text: &str) -> Result<Vec<GenSpec>> {
        let bad = |message: String| SimError::GenSpec { spec: text.to_owned(), message };
        let rest = text
            .strip_prefix(GEN_PREFIX)
            .ok_or_else(|| bad(format!("does not start with {GEN_PREFIX:?}")))?;
        let mut fields = rest.split(':');
        let kind_name = fields.next().unwrap_or_default();
        let kind: GenKind = kind_name.parse().map_err(|_| {
            bad(format!("unknown kind {kind_name:?} of generated world (kinds: {})", GenKind::names()))
        })?;
        let seeds = fields.next().ok_or_else(|| bad("no seed after the kind".into()))?;
        let seed = |s: &str| {
            s.parse::<u64>()
                .map_err(|_| bad(format!("seed {s:?} is not a whole number in 0..=18446744073709551615")))
        };
        // The seeds first..=last.
        let (first, last) = if let Some((a, b)) = seeds.split_once("..=") {
            (seed(a)?, seed(b)?)
        } else if let Some((a, b)) = seeds.split_once("..") {
            let (a, b) = (seed(a)?, seed(b)?);
            (a, b.checked_sub(1).ok_or_else(|| bad(format!("the seed range {seeds} is empty")))?)
        } else {
            let s = seed(seeds)?;
            (s, s)
        };
        if last < first {
            return Err(bad(format!("the seed range {seeds} is empty")));
        }
        let count = u128::from(last - first) + 1;
        if count > u128::from(MAX_FAMILY) {
            return Err(bad(format!(
                "the seed range {seeds} holds {count} worlds (the limit is {MAX_FAMILY})"
            )));
        }
        let mut params = GenParams::new();
        for field in fields {
            let (key, value) =
                field.split_once('=').ok_or_else(|| bad(format!("parameter {field:?} is not key=value")))?;
            let number: f64 = value
                .parse()
                .map_err(|_| bad(format!("parameter {key:?} has value {value:?}, not a number")))?;
            if params.get(key).is_some() {
                return Err(bad(format!("parameter {key:?} is given twice")));
            }
            params.set(key, number);
        }
        Ok((first..=last).map(|seed| GenSpec { kind, seed, params: params.clone() }).collect())
    }

    /// Generates the world (see [`World::generate`]).
    pub fn generate(&self) -> Result<World> {
        World::generate(self.kind, self.seed, &self.params)
    }
}

impl FromStr for GenSpec {
    type Err = SimError;

    /// Parses the spec of one world; a family (`a..b`) is an error.
    fn from_str(s: &str) -> Result<Self> {
        let mut specs = Self::parse_family(s)?;
        match (specs.pop(), specs.is_empty()) {
            (Some(one), true) => Ok(one),
            _ => Err(SimError::GenSpec {
                spec: s.to_owned(),
                message: "names several worlds (a seed range) where one is expected".into(),
            }),
        }
    }
}

impl fmt::Display for GenSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{GEN_PREFIX}{}:{}", self.kind, self.seed)?;
        if !self.params.is_empty() {
            write!(f, ":{}", self.params)?;
        }
        Ok(())
    }
}

impl World {
    /// Generates a world of `kind` from `seed` with `params` (each kind's keys, defaults and
    /// limits: [`GenKind::params`]). The world's name and source are its canonical spec
    /// (`gen:maze:3:width=1.4`). It is built and checked like a loaded world (closed, start
    /// pose free of obstacles). An unknown key or a value out of its limits is a
    /// [`SimError::Config`] naming `kind.key`, the value and the limit.
    pub fn generate(kind: GenKind, seed: u64, params: &GenParams) -> Result<World> {
        let values = params::resolve(kind.name(), kind.params(), params)?;
        let label = GenSpec { kind, seed, params: params.clone() }.to_string();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let raster::Layout { obstacles, start } = (kind.layout_fn())(&values, &mut rng, &label)?;
        World::from_spec(WorldSpec {
            name: label.clone(),
            source: label,
            start: Some((start, 0)),
            obstacles: obstacles.into_iter().map(|o| (o, 0)).collect(),
            points: Vec::new(),
            outlines: Vec::new(),
            movers: Vec::new(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_spec_round_trips_through_its_canonical_text() {
        let spec: GenSpec = "gen:maze:3:width=1.40:cols=8".parse().unwrap();
        assert_eq!(spec.kind, GenKind::Maze);
        assert_eq!(spec.seed, 3);
        assert_eq!(spec.to_string(), "gen:maze:3:cols=8:width=1.4");
        assert_eq!(spec.to_string().parse::<GenSpec>().unwrap(), spec);
        assert_eq!("gen:hall:0".parse::<GenSpec>().unwrap().to_string(), "gen:hall:0");
    }

    #[test]
    fn families_expand_half_open_and_inclusive_ranges() {
        let seeds = |t: &str| GenSpec::parse_family(t).unwrap().iter().map(|s| s.seed).collect::<Vec<_>>();
        assert_eq!(seeds("gen:rooms:2..5"), vec![2, 3, 4]);
        assert_eq!(seeds("gen:rooms:2..=5:door=1"), vec![2, 3, 4, 5]);
        assert_eq!(seeds("gen:rooms:7"), vec![7]);
        assert_eq!(seeds(&format!("gen:rooms:{}", u64::MAX)), vec![u64::MAX]);
        assert!("gen:maze:0..3".parse::<GenSpec>().unwrap_err().to_string().contains("several worlds"));
    }

    #[test]
    fn bad_specs_name_the_problem() {
        let err = |t: &str| GenSpec::parse_family(t).unwrap_err().to_string();
        let msg = err("gen:blob:1");
        assert!(msg.contains("\"blob\"") && msg.contains("maze, rooms, hall, network"), "{msg}");
        assert!(err("gen:maze").contains("no seed"));
        assert!(err("gen:maze:x").contains("\"x\""));
        assert!(err("gen:maze:5..5").contains("empty"));
        assert!(err("gen:maze:0..5000").contains("limit is 1000"));
        assert!(err("gen:maze:1:width").contains("key=value"));
        assert!(err("gen:maze:1:width=wide").contains("\"wide\""));
        assert!(err("gen:maze:1:width=1:width=2").contains("twice"));
    }
}
