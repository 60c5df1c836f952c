//! `rooms`: a `cols × rows` grid of square rooms `size` metres wide, joined by doorways `door`
//! wide along a random spanning tree plus a fraction `extra` of the other walls between rooms,
//! with up to `boxes` boxes of furniture against the walls (never within 1 m of a doorway or of
//! another box, never in the start room).

use rand::RngExt;
use rand_chacha::ChaCha8Rng;

use super::lattice::{extra_edges, spanning_tree};
use super::params::{ParamDef, table_mismatch, too_large};
use super::raster::{Layout, Rect, Squares, WALL_M, walls_around};
use crate::error::Result;
use crate::world::Obstacle;

/// Least distance from a doorway to a room's corner (m).
const DOOR_CORNER_M: f64 = 0.5;

/// Least free gap kept between a box and a doorway or another box (m).
const BOX_GAP_M: f64 = 1.0;

/// Tries to place each box before it is left out.
const BOX_TRIES: usize = 50;

/// The rooms' parameters, in the order [`layout`] takes them.
pub(super) const PARAMS: &[ParamDef] = &[
    ParamDef::count("cols", 3.0, 1.0, 12.0, "rooms along x"),
    ParamDef::count("rows", 2.0, 1.0, 12.0, "rooms along y"),
    ParamDef::real("size", 4.0, 2.5, 12.0, "room width and depth (m)"),
    ParamDef::real("door", 1.2, 0.8, 11.0, "doorway width (m); at most size − 1"),
    ParamDef::count("boxes", 3.0, 0.0, 100.0, "boxes of furniture (fewer when they do not fit)"),
    ParamDef::real(
        "extra",
        0.3,
        0.0,
        1.0,
        "fraction of the walls off the spanning tree that get a doorway too",
    ),
];

/// The rooms for the values of [`PARAMS`]; the start is the centre of room (0, 0), facing +x.
pub(super) fn layout(values: &[f64], rng: &mut ChaCha8Rng, label: &str) -> Result<Layout> {
    let &[cols, rows, size, door, boxes, extra] = values else {
        return Err(table_mismatch("rooms"));
    };
    if door > size - 2.0 * DOOR_CORNER_M {
        return Err(too_large(
            "rooms",
            "door",
            door,
            size - 2.0 * DOOR_CORNER_M,
            &format!("size − 2 × {DOOR_CORNER_M} m, so that a doorway keeps clear of the corners"),
        ));
    }
    let (cols, rows) = (cols as usize, rows as usize);
    let pitch = size + WALL_M;
    let squares = Squares { origin: WALL_M, pitch, side: size };
    let mut free = squares.all(cols, rows);
    let tree = spanning_tree(cols, rows, rng);
    let links = extra_edges(cols, rows, &tree, extra, rng);
    let mut doors: Vec<Rect> = Vec::with_capacity(tree.len() + links.len());
    for &(a, b) in tree.iter().chain(&links) {
        let [x0, y0] = squares.corner((a.0.min(b.0), a.1.min(b.1)));
        let along = rng.random_range(DOOR_CORNER_M..=size - DOOR_CORNER_M - door);
        doors.push(if a.1 == b.1 {
            Rect::new(x0 + size, y0 + along, x0 + pitch, y0 + along + door)
        } else {
            Rect::new(x0 + along, y0 + size, x0 + along + door, y0 + pitch)
        });
    }
    free.extend_from_slice(&doors);
    let mut obstacles = walls_around(&free, WALL_M, label)?;
    let furniture = place_boxes(boxes as usize, (cols, rows), &squares, &doors, rng);
    obstacles.extend(furniture.iter().map(|r| Obstacle::Box {
        center: [f64::midpoint(r.x0, r.x1), f64::midpoint(r.y0, r.y1)],
        size: [r.x1 - r.x0, r.y1 - r.y0],
        angle_deg: 0.0,
    }));
    Ok(Layout { obstacles, start: squares.start(0.0) })
}

/// Up to `count` boxes flush against a wall of a random room other than (0, 0), each at least
/// [`BOX_GAP_M`] from every doorway and every other box.
fn place_boxes(
    count: usize,
    (cols, rows): (usize, usize),
    squares: &Squares,
    doors: &[Rect],
    rng: &mut ChaCha8Rng,
) -> Vec<Rect> {
    let size = squares.side;
    let mut placed: Vec<Rect> = Vec::with_capacity(count);
    for _ in 0..count {
        for _ in 0..BOX_TRIES {
            let room = rng.random_range(0..(cols * rows) as u32) as usize;
            let (long, deep) = (rng.random_range(0.5..1.2), rng.random_range(0.4..0.8));
            let side = rng.random_range(0..4_u32);
            let along = rng.random_range(1.2..=size - 1.2);
            if room == 0 {
                continue;
            }
            let [x0, y0] = squares.corner((room % cols, room / cols));
            let (x1, y1) = (x0 + size, y0 + size);
            let (a, h) = (along - long / 2.0, long);
            let r = match side {
                0 => Rect::new(x0 + a, y0, x0 + a + h, y0 + deep),
                1 => Rect::new(x0 + a, y1 - deep, x0 + a + h, y1),
                2 => Rect::new(x0, y0 + a, x0 + deep, y0 + a + h),
                _ => Rect::new(x1 - deep, y0 + a, x1, y0 + a + h),
            };
            if doors.iter().chain(&placed).all(|d| !r.overlaps_within(d, BOX_GAP_M)) {
                placed.push(r);
                break;
            }
        }
    }
    placed
}
