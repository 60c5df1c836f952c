//! `maze`: a perfect maze of `cols × rows` square cells drawn by the recursive backtracker
//! (long corridors, many dead ends), `width` metres wide, behind solid walls `wall` thick;
//! `loops` opens a fraction of the remaining walls between cells.

use rand_chacha::ChaCha8Rng;

use super::lattice::{extra_edges, heading, spanning_tree};
use super::params::{ParamDef, table_mismatch};
use super::raster::{Layout, Squares, walls_around};
use crate::error::Result;

/// The maze's parameters, in the order [`layout`] takes them.
pub(super) const PARAMS: &[ParamDef] = &[
    ParamDef::real("width", 2.0, 1.0, 5.0, "corridor width (m)"),
    ParamDef::real("wall", 0.2, 0.05, 1.0, "wall thickness (m)"),
    ParamDef::count("cols", 6.0, 2.0, 40.0, "cells along x"),
    ParamDef::count("rows", 5.0, 2.0, 40.0, "cells along y"),
    ParamDef::real("loops", 0.0, 0.0, 1.0, "fraction of the walls left between cells that are opened too"),
];

/// The maze for the values of [`PARAMS`]; the start is the centre of cell (0, 0), facing its
/// passage.
pub(super) fn layout(values: &[f64], rng: &mut ChaCha8Rng, label: &str) -> Result<Layout> {
    let &[width, wall, cols, rows, loops] = values else {
        return Err(table_mismatch("maze"));
    };
    let (cols, rows) = (cols as usize, rows as usize);
    let squares = Squares { origin: wall, pitch: width + wall, side: width };
    let mut free = squares.all(cols, rows);
    let tree = spanning_tree(cols, rows, rng);
    let extra = extra_edges(cols, rows, &tree, loops, rng);
    // Each passage: two cells and the wall between them.
    free.extend(tree.iter().chain(&extra).map(|&e| squares.span(e)));
    let obstacles = walls_around(&free, wall, label)?;
    let theta = tree.first().map_or(0.0, |&(a, b)| heading(a, b));
    Ok(Layout { obstacles, start: squares.start(theta) })
}
