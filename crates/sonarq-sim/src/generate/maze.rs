//! `maze`: a perfect maze of `cols × rows` square cells drawn by the recursive backtracker
//! (long corridors, many dead ends), `width` metres wide, behind solid walls `wall` thick;
//! `loops` opens a fraction of the remaining walls between cells.

use rand_chacha::ChaCha8Rng;

use super::lattice::{extra_edges, heading, spanning_tree};
use super::params::{ParamDef, table_mismatch};
use super::raster::{Layout, Rect, walls_around};
use crate::error::Result;
use crate::pose::Pose;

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
    let pitch = width + wall;
    let corner = |x: usize, y: usize| [wall + x as f64 * pitch, wall + y as f64 * pitch];
    let mut free: Vec<Rect> = Vec::with_capacity(2 * cols * rows);
    for y in 0..rows {
        for x in 0..cols {
            let [x0, y0] = corner(x, y);
            free.push(Rect::new(x0, y0, x0 + width, y0 + width));
        }
    }
    let tree = spanning_tree(cols, rows, rng);
    let extra = extra_edges(cols, rows, &tree, loops, rng);
    for &(a, b) in tree.iter().chain(&extra) {
        let [x0, y0] = corner(a.0.min(b.0), a.1.min(b.1));
        let [x1, y1] = corner(a.0.max(b.0), a.1.max(b.1));
        // The cells and the wall between them.
        free.push(Rect::new(x0, y0, x1 + width, y1 + width));
    }
    let obstacles = walls_around(&free, wall, label)?;
    let [x, y] = corner(0, 0);
    let theta = tree.first().map_or(0.0, |&(a, b)| heading(a, b));
    Ok(Layout { obstacles, start: Pose::new(x + width / 2.0, y + width / 2.0, theta) })
}
