//! The PNG figures decode, have their size, and show what they were given where it belongs.

use image::RgbImage;
use sonarq_record::plots::{FAILURE_RGB, LEARNING_SIZE_PX, TRAJECTORY_SIZE_PX, WALL_RGB};
use sonarq_record::{
    LearningPoint, RecordError, TrajectoryPlot, path_colour, plot_learning, plot_trajectory,
};

fn decode(path: &std::path::Path) -> RgbImage {
    image::open(path).unwrap_or_else(|e| panic!("{} decodes: {e}", path.display())).to_rgb8()
}

fn close(a: [u8; 3], b: [u8; 3], tol: i32) -> bool {
    a.iter().zip(b).all(|(&x, y)| (i32::from(x) - i32::from(y)).abs() <= tol)
}

/// Pixels within `radius` of `(x, y)` matching `pred`.
fn count_near(img: &RgbImage, (x, y): (i32, i32), radius: i32, pred: impl Fn([u8; 3]) -> bool) -> usize {
    let mut n = 0;
    for yy in (y - radius)..=(y + radius) {
        for xx in (x - radius)..=(x + radius) {
            if xx >= 0 && yy >= 0 && (xx as u32) < img.width() && (yy as u32) < img.height() {
                n += usize::from(pred(img.get_pixel(xx as u32, yy as u32).0));
            }
        }
    }
    n
}

fn box_walls() -> Vec<[f64; 4]> {
    vec![[0.0, 0.0, 10.0, 0.0], [10.0, 0.0, 10.0, 10.0], [10.0, 10.0, 0.0, 10.0], [0.0, 10.0, 0.0, 0.0]]
}

/// A spiral from (2, 5) outwards, 400 points.
fn spiral() -> Vec<[f64; 2]> {
    (0..400)
        .map(|i| {
            let t = f64::from(i) / 400.0;
            let (r, a) = (0.5 + 3.0 * t, 12.0 * t);
            [5.0 + r * a.cos(), 5.0 + r * a.sin()]
        })
        .collect()
}

#[test]
fn trajectory_shows_walls_path_by_time_and_failures_where_they_happened() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("trajectory.png");
    let walls = box_walls();
    let points = spiral();
    let failures = [[5.0, 9.0], [1.0, 1.0]];
    let plot = TrajectoryPlot::new(&walls, &points, &failures, "test box — steps 0–400");
    plot_trajectory(&path, &plot).expect("plot");

    let img = decode(&path);
    assert_eq!((img.width(), img.height()), TRAJECTORY_SIZE_PX, "default size");
    let layout = plot.layout();

    let wall_mid = layout.to_pixel([5.0, 0.0]);
    assert!(
        count_near(&img, wall_mid, 2, |p| close(p, WALL_RGB, 30)) > 0,
        "black wall pixels at the bottom wall"
    );

    let first = layout.to_pixel(points[0]);
    let last = layout.to_pixel(points[points.len() - 1]);
    assert!(
        count_near(&img, first, 3, |p| close(p, path_colour(0.0), 40)) > 0,
        "early (blue) pixels at the start"
    );
    assert!(
        count_near(&img, last, 3, |p| close(p, path_colour(1.0), 40)) > 0,
        "late (amber) pixels at the end"
    );
    assert_eq!(
        count_near(&img, first, 3, |p| close(p, path_colour(1.0), 40)),
        0,
        "the start is not late-coloured"
    );

    for f in failures {
        let at = layout.to_pixel(f);
        let red = count_near(&img, at, 6, |p| close(p, FAILURE_RGB, 40));
        assert!(red >= 10, "a red cross at {f:?} → {at:?}: {red} red pixels");
    }
    // No red far from the failures (the ramp never turns red).
    let centre = layout.to_pixel([5.0, 5.0]);
    assert_eq!(count_near(&img, centre, 20, |p| close(p, FAILURE_RGB, 40)), 0, "no red where no failure is");
}

#[test]
fn trajectory_respects_size_and_aspect() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("wide.png");
    let walls = [[0.0, 0.0, 20.0, 0.0], [20.0, 0.0, 20.0, 2.0]];
    let plot =
        TrajectoryPlot { width_px: 640, height_px: 300, ..TrajectoryPlot::new(&walls, &[], &[], "wide") };
    plot_trajectory(&path, &plot).expect("plot");
    let img = decode(&path);
    assert_eq!((img.width(), img.height()), (640, 300), "requested size");
    let l = plot.layout();
    let (x0, y0) = l.to_pixel([0.0, 0.0]);
    let (x1, y1) = l.to_pixel([20.0, 2.0]);
    let (sx, sy) = (f64::from(x1 - x0) / 20.0, f64::from(y0 - y1) / 2.0);
    assert!((sx - sy).abs() < 0.6, "equal aspect: {sx} vs {sy} px/m");
}

#[test]
fn empty_and_non_finite_inputs_draw_without_panicking() {
    let dir = tempfile::tempdir().expect("temp dir");
    let empty = dir.path().join("empty.png");
    plot_trajectory(&empty, &TrajectoryPlot::new(&[], &[], &[], "")).expect("empty plot");
    let img = decode(&empty);
    assert_eq!((img.width(), img.height()), TRAJECTORY_SIZE_PX, "size");

    let nan = f64::NAN;
    let walls = [[0.0, 0.0, 5.0, 0.0], [nan, 0.0, 1.0, 1.0], [0.0, f64::INFINITY, 1.0, 1.0]];
    let points = [[1.0, 1.0], [nan, 2.0], [2.0, 2.0], [3.0, 2.5], [f64::INFINITY, 0.0]];
    let failures = [[nan, nan], [2.0, 2.0]];
    let path = dir.path().join("nan.png");
    plot_trajectory(&path, &TrajectoryPlot::new(&walls, &points, &failures, "NaN")).expect("NaN plot");
    decode(&path);

    let one = dir.path().join("one.png");
    plot_trajectory(&one, &TrajectoryPlot::new(&[], &[[1e9, -1e9]], &[], "far away")).expect("one point");
    decode(&one);
}

#[test]
fn bad_sizes_and_unwritable_paths_are_errors() {
    let dir = tempfile::tempdir().expect("temp dir");
    let tiny = TrajectoryPlot { width_px: 10, ..TrajectoryPlot::new(&[], &[], &[], "") };
    let err = plot_trajectory(&dir.path().join("t.png"), &tiny).expect_err("too small");
    assert!(matches!(err, RecordError::InvalidConfig { field: "TrajectoryPlot::width_px", .. }), "{err}");

    let missing = dir.path().join("no such dir").join("t.png");
    let err = plot_trajectory(&missing, &TrajectoryPlot::new(&[], &[], &[], "")).expect_err("no folder");
    assert!(matches!(&err, RecordError::Io { path, .. } if *path == missing), "names the file: {err}");
    let err = plot_learning(&missing, &[], "").expect_err("no folder");
    assert!(err.to_string().contains("no such dir"), "names the file: {err}");
}

#[test]
fn learning_curve_has_both_panels() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("learning.png");
    let curve: Vec<LearningPoint> = (1..=40)
        .map(|i| {
            let d = f64::from(i) * 25.0;
            let f = 30.0 / f64::from(i);
            LearningPoint { distance_m: d, failures_per_100m: f, m_per_failure: 100.0 / f }
        })
        .chain([LearningPoint { distance_m: f64::NAN, failures_per_100m: 1.0, m_per_failure: f64::INFINITY }])
        .collect();
    plot_learning(&path, &curve, "test box").expect("plot");
    let img = decode(&path);
    assert_eq!((img.width(), img.height()), LEARNING_SIZE_PX, "size");
    let (w, h) = LEARNING_SIZE_PX;
    let half = h / 2;
    let count = |rows: std::ops::Range<u32>, rgb: [u8; 3]| {
        rows.flat_map(|y| (0..w).map(move |x| (x, y)))
            .filter(|&(x, y)| close(img.get_pixel(x, y).0, rgb, 30))
            .count()
    };
    assert!(count(0..half, [200, 40, 40]) > 100, "failures per 100 m drawn in the top panel");
    assert!(count(half..h, [40, 70, 200]) > 100, "metres per failure drawn in the bottom panel");
    assert_eq!(count(half..h, [200, 40, 40]), 0, "…and not the other way round");

    let empty = dir.path().join("empty.png");
    plot_learning(&empty, &[], "no windows yet").expect("empty curve");
    decode(&empty);
}
