//! Property tests of the spatial queries against brute force: the edge grid's ray casts equal
//! the linear scan of every edge (the `RaySet` over the whole scene), and the scene's clearance
//! queries equal the least exact distance over every part.

use proptest::prelude::*;

use super::build;
use super::edge_grid::EdgeGrid;
use super::query::Scene;
use super::spec::{Bounds, Obstacle};
use crate::geom::P2;
use crate::narrow::{self, Part, RaySet};

/// A random world: boxes on a 0.1 m lattice (so that many abut and share edge lines, as a grid
/// map's do), rotated boxes, wall segments and discs, inside a 20 x 12 m frame.
fn world() -> impl Strategy<Value = Vec<Obstacle>> {
    let lattice_box = (0_i32..200, 0_i32..120, 1_i32..12, 1_i32..12).prop_map(|(x, y, w, h)| {
        let (w, h) = (f64::from(w) * 0.1, f64::from(h) * 0.1);
        Obstacle::Box {
            center: [f64::from(x) * 0.1 + w / 2.0, f64::from(y) * 0.1 + h / 2.0],
            size: [w, h],
            angle_deg: 0.0,
        }
    });
    let rotated = (0.5..19.5_f64, 0.5..11.5_f64, 0.05..1.0_f64, 0.05..1.0_f64, -90.0..90.0_f64)
        .prop_map(|(x, y, w, h, a)| Obstacle::Box { center: [x, y], size: [w, h], angle_deg: a });
    let wall = (0.0..20.0_f64, 0.0..12.0_f64, 0.0..20.0_f64, 0.0..12.0_f64).prop_filter_map(
        "a wall needs length",
        |(x0, y0, x1, y1)| {
            ((x1 - x0).hypot(y1 - y0) > 1e-3)
                .then(|| Obstacle::Wall { points: vec![[x0, y0], [x1, y1]], closed: false })
        },
    );
    let disc = (0.5..19.5_f64, 0.5..11.5_f64, 0.05..0.6_f64)
        .prop_map(|(x, y, r)| Obstacle::Circle { center: [x, y], radius: r });
    (
        prop::collection::vec(lattice_box, 100..220),
        prop::collection::vec(rotated, 0..20),
        prop::collection::vec(wall, 0..20),
        prop::collection::vec(disc, 0..4),
    )
        .prop_map(|(mut boxes, rotated, walls, discs)| {
            boxes.extend(rotated);
            boxes.extend(walls);
            boxes.extend(discs);
            boxes.push(Obstacle::Wall {
                points: vec![[-0.5, -0.5], [20.5, -0.5], [20.5, 12.5], [-0.5, 12.5]],
                closed: true,
            });
            boxes
        })
}

/// The parts and bounds of `obstacles`.
fn parts_of(obstacles: &[Obstacle]) -> (Vec<Part>, Bounds) {
    let numbered: Vec<(Obstacle, usize)> = obstacles.iter().cloned().map(|o| (o, 0)).collect();
    let built = build::build(&numbered, "random").expect("valid random world");
    (built.parts, built.bounds)
}

/// A ray from anywhere in (or somewhat outside) the world, in any direction, of any range.
fn ray() -> impl Strategy<Value = (P2, P2, f64)> {
    (-3.0..23.0_f64, -3.0..15.0_f64, -std::f64::consts::PI..std::f64::consts::PI, 0.05..30.0_f64)
        .prop_map(|(x, y, a, max)| ([x, y], [a.cos(), a.sin()], max))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn the_edge_grid_finds_the_nearest_hit_of_the_linear_scan(
        obstacles in world(),
        rays in prop::collection::vec(ray(), 200),
        axis_rays in prop::collection::vec((0_i32..200, 0_i32..120, 0_usize..4), 50),
    ) {
        let (parts, b) = parts_of(&obstacles);
        let grid = EdgeGrid::new(&parts, [b.min_x, b.min_y], [b.max_x, b.max_y]);
        let mut linear = RaySet::default();
        linear.rebuild([b.min_x, b.min_y], &parts);
        // Rays along the lattice lines too: they graze the boxes' shared edges and corners.
        let axis = axis_rays.into_iter().map(|(x, y, k)| {
            let d = [[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]][k];
            ([f64::from(x) * 0.1, f64::from(y) * 0.1], d, 25.0)
        });
        for (o, d, max) in rays.into_iter().chain(axis) {
            let (got, want) = (grid.cast(o, d, max), linear.nearest(o, d, max));
            // Equal but for the tie between two edges through one point (a shared corner).
            prop_assert!((got - want).abs() <= 1e-9, "from {:?} along {:?}: grid {} scan {}", o, d, got, want);
        }
    }

    #[test]
    fn scene_clearances_equal_the_least_distance_over_every_part(
        obstacles in world(),
        cores in prop::collection::vec((0.0..20.0_f64, 0.0..12.0_f64, 0.0..0.4_f64, 0.0..0.5_f64, 0.0..3.0_f64), 100),
    ) {
        let (parts, _) = parts_of(&obstacles);
        let numbered: Vec<(Obstacle, usize)> = obstacles.iter().cloned().map(|o| (o, 0)).collect();
        let built = build::build(&numbered, "random").expect("valid random world");
        let scene = Scene::new(built.colliders, built.parts, None, built.bounds);
        for (x, y, half, radius, max) in cores {
            // A point, a segment and a square core.
            let square = [[x - half, y - half], [x + half, y - half], [x + half, y + half], [x - half, y + half]];
            let shapes: [&[P2]; 3] = [&[[x, y]], &[[x, y], [x + half, y + half / 2.0]], &square];
            for core in shapes {
                let want = parts.iter().map(|p| narrow::distance_to_part(core, radius, p)).fold(max, f64::min);
                let got = scene.clearance_within(core, radius, max);
                prop_assert_eq!(got, want, "core {:?} radius {} cap {}", core, radius, max);
            }
        }
    }
}
