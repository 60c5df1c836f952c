//! Random graphs on a `cols × rows` lattice: a spanning tree drawn by randomised depth-first
//! search (the recursive backtracker: long passages, many dead ends), plus a fraction of the
//! remaining lattice edges.

use std::cmp::Ordering;

use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// A lattice node `(column, row)`.
pub(crate) type Node = (usize, usize);

/// An edge between two lattice neighbours, `from` → `to` as the search took it.
pub(crate) type Edge = (Node, Node);

/// The heading (radians) from lattice node `from` to its neighbour `to`.
pub(crate) fn heading(from: (usize, usize), to: (usize, usize)) -> f64 {
    match (to.0.cmp(&from.0), to.1.cmp(&from.1)) {
        (Ordering::Greater, _) => 0.0,
        (Ordering::Less, _) => std::f64::consts::PI,
        (_, Ordering::Greater) => std::f64::consts::FRAC_PI_2,
        _ => -std::f64::consts::FRAC_PI_2,
    }
}

/// A uniform index below `n` (> 0), drawn as a `u32` so that it is the same on every platform.
fn index_below(rng: &mut ChaCha8Rng, n: usize) -> usize {
    rng.random_range(0..n as u32) as usize
}

/// A spanning tree of the `cols × rows` lattice by randomised depth-first search from (0, 0),
/// its edges in the order they were taken (the first leaves (0, 0)).
pub(crate) fn spanning_tree(cols: usize, rows: usize, rng: &mut ChaCha8Rng) -> Vec<Edge> {
    let mut seen = vec![false; cols * rows];
    let mut stack = vec![(0, 0)];
    seen[0] = true;
    let mut edges = Vec::with_capacity(cols * rows);
    while let Some(&(x, y)) = stack.last() {
        let mut next: Vec<Node> = Vec::with_capacity(4);
        if x + 1 < cols {
            next.push((x + 1, y));
        }
        if x > 0 {
            next.push((x - 1, y));
        }
        if y + 1 < rows {
            next.push((x, y + 1));
        }
        if y > 0 {
            next.push((x, y - 1));
        }
        next.retain(|&(a, b)| !seen[b * cols + a]);
        if next.is_empty() {
            stack.pop();
            continue;
        }
        let to = next[index_below(rng, next.len())];
        seen[to.1 * cols + to.0] = true;
        edges.push(((x, y), to));
        stack.push(to);
    }
    edges
}

/// The lattice edges not in `tree`, of which `fraction` (rounded) are drawn at random, in
/// lattice order.
pub(crate) fn extra_edges(
    cols: usize,
    rows: usize,
    tree: &[Edge],
    fraction: f64,
    rng: &mut ChaCha8Rng,
) -> Vec<Edge> {
    let key = |(a, b): Edge| if a <= b { (a, b) } else { (b, a) };
    let mut in_tree: Vec<Edge> = tree.iter().map(|&e| key(e)).collect();
    in_tree.sort_unstable();
    let mut rest: Vec<Edge> = Vec::new();
    for y in 0..rows {
        for x in 0..cols {
            for to in [(x + 1, y), (x, y + 1)] {
                if to.0 < cols && to.1 < rows && in_tree.binary_search(&((x, y), to)).is_err() {
                    rest.push(((x, y), to));
                }
            }
        }
    }
    let take = ((fraction * rest.len() as f64).round() as usize).min(rest.len());
    // A partial Fisher-Yates shuffle: the first `take` are a uniform sample.
    for i in 0..take {
        let j = i + index_below(rng, rest.len() - i);
        rest.swap(i, j);
    }
    rest.truncate(take);
    rest
}

#[cfg(test)]
mod tests {
    use rand::SeedableRng;

    use super::*;

    #[test]
    fn the_tree_spans_the_lattice_with_neighbour_edges() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let (cols, rows) = (6, 4);
        let tree = spanning_tree(cols, rows, &mut rng);
        assert_eq!(tree.len(), cols * rows - 1);
        let mut reached = vec![false; cols * rows];
        reached[0] = true;
        for ((a, b), (c, d)) in &tree {
            assert!(reached[b * cols + a], "edges grow from the reached part");
            assert_eq!(a.abs_diff(*c) + b.abs_diff(*d), 1, "neighbours");
            reached[d * cols + c] = true;
        }
        assert!(reached.iter().all(|&r| r));
    }

    #[test]
    fn extra_edges_are_new_and_their_count_follows_the_fraction() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let tree = spanning_tree(5, 5, &mut rng);
        // 40 lattice edges, 24 in the tree: 16 left.
        assert!(extra_edges(5, 5, &tree, 0.0, &mut rng).is_empty());
        assert_eq!(extra_edges(5, 5, &tree, 1.0, &mut rng).len(), 16);
        let half = extra_edges(5, 5, &tree, 0.5, &mut rng);
        assert_eq!(half.len(), 8);
        for (a, b) in half {
            assert!(!tree.contains(&(a, b)) && !tree.contains(&(b, a)));
        }
    }
}
