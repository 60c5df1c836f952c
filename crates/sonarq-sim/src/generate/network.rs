//! `network`: a corridor network on a `cols × rows` lattice of junctions `spacing` metres
//! apart — corridors `width` wide along a random spanning tree (its leaves are dead ends) plus
//! a fraction `extra` of the lattice's other links.

use rand_chacha::ChaCha8Rng;

use super::lattice::{extra_edges, heading, spanning_tree};
use super::params::{ParamDef, table_mismatch, too_large};
use super::raster::{Layout, Squares, WALL_M, walls_around};
use crate::error::Result;

/// Least solid wall between two parallel corridors (m): `spacing − width`.
const MIN_GAP_M: f64 = 0.5;

/// The network's parameters, in the order [`layout`] takes them.
pub(super) const PARAMS: &[ParamDef] = &[
    ParamDef::count("cols", 4.0, 2.0, 20.0, "junctions along x"),
    ParamDef::count("rows", 3.0, 2.0, 20.0, "junctions along y"),
    ParamDef::real("spacing", 5.0, 2.0, 20.0, "distance between neighbouring junctions (m)"),
    ParamDef::real("width", 2.0, 1.0, 5.0, "corridor width (m); at most spacing − 0.5"),
    ParamDef::real(
        "extra",
        0.2,
        0.0,
        1.0,
        "fraction of the links off the spanning tree that are corridors too",
    ),
];

/// The network for the values of [`PARAMS`]; the start is the centre of junction (0, 0),
/// facing its first corridor.
pub(super) fn layout(values: &[f64], rng: &mut ChaCha8Rng, label: &str) -> Result<Layout> {
    let &[cols, rows, spacing, width, extra] = values else {
        return Err(table_mismatch("network"));
    };
    if width > spacing - MIN_GAP_M {
        return Err(too_large(
            "network",
            "width",
            width,
            spacing - MIN_GAP_M,
            &format!("spacing − {MIN_GAP_M} m, so that parallel corridors keep a wall between them"),
        ));
    }
    let (cols, rows) = (cols as usize, rows as usize);
    let squares = Squares { origin: WALL_M, pitch: spacing, side: width };
    let tree = spanning_tree(cols, rows, rng);
    let links = extra_edges(cols, rows, &tree, extra, rng);
    let free: Vec<_> = tree.iter().chain(&links).map(|&e| squares.span(e)).collect();
    let obstacles = walls_around(&free, WALL_M, label)?;
    let theta = tree.first().map_or(0.0, |&(a, b)| heading(a, b));
    Ok(Layout { obstacles, start: squares.start(theta) })
}
