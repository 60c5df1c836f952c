//! Hostile world paths and files fail fast, in bounded memory, with an error naming the file and
//! the limit: a symlink to `/dev/zero` under every extension (its metadata says 0 bytes), a ROS
//! map whose image is `/dev/zero`, a FIFO (opening it would block), a directory, files over the
//! byte limits (sparse, so the test stays cheap), and files whose size is fine but whose content
//! is not: a checkerboard occupancy image, and more obstacles, DATA points or segments than the
//! documented limits.

use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::Duration;

use sonarq_sim::formats::{self, MAX_GRID_BOXES, MAX_TEXT_BYTES, aria, ros};
use sonarq_sim::world::{MAX_OBSTACLES, MAX_POLYGON_POINTS, MAX_SEGMENTS};
use sonarq_sim::{Obstacle, SimError, World};

/// The error `World::load(path)` gives, from a thread, failing the test if it takes longer than
/// `limit` (a blocking open of a FIFO, an endless read of a device).
fn load_error_within(path: &Path, limit: Duration) -> String {
    let (send, receive) = mpsc::channel();
    let owned = path.to_path_buf();
    std::thread::spawn(move || {
        let result = World::load(&owned).map(|w| w.obstacles().len());
        let _ = send.send(result);
    });
    match receive.recv_timeout(limit) {
        Ok(Ok(n)) => panic!("{}: loaded a world of {n} obstacles", path.display()),
        Ok(Err(e)) => e.to_string(),
        Err(e) => panic!("{}: no answer within {limit:?} (blocked or reading forever): {e}", path.display()),
    }
}

fn load_error(path: &Path) -> String {
    load_error_within(path, Duration::from_secs(60))
}

fn assert_mentions(msg: &str, needles: &[&str]) {
    for n in needles {
        assert!(msg.contains(n), "{msg:?} should mention {n:?}");
    }
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).expect("write");
    p
}

#[cfg(unix)]
#[test]
fn a_symlink_to_dev_zero_is_refused_under_every_extension() {
    let dir = tempfile::tempdir().expect("tempdir");
    for ext in formats::supported_extensions() {
        let link = dir.path().join(format!("zero.{ext}"));
        std::os::unix::fs::symlink("/dev/zero", &link).expect("symlink");
        let msg = load_error_within(&link, Duration::from_secs(10));
        assert_mentions(&msg, &[&link.display().to_string(), "character device", "not a regular file"]);
    }
}

#[cfg(unix)]
#[test]
fn a_ros_map_whose_image_is_dev_zero_is_refused() {
    let dir = tempfile::tempdir().expect("tempdir");
    let yaml = write(dir.path(), "zero.yaml", b"image: /dev/zero\nresolution: 0.05\n");
    let msg = load_error_within(&yaml, Duration::from_secs(10));
    assert_mentions(&msg, &["zero.yaml:1:", "/dev/zero", "character device"]);
    std::os::unix::fs::symlink("/dev/zero", dir.path().join("link.pgm")).expect("symlink");
    let yaml = write(dir.path(), "link.yaml", b"image: link.pgm\nresolution: 0.05\n");
    assert_mentions(&load_error_within(&yaml, Duration::from_secs(10)), &["link.pgm", "character device"]);
}

#[cfg(unix)]
#[test]
fn a_fifo_is_refused_without_blocking() {
    let dir = tempfile::tempdir().expect("tempdir");
    for name in ["pipe.toml", "pipe.pgm"] {
        let fifo = dir.path().join(name);
        let status = std::process::Command::new("mkfifo").arg(&fifo).status().expect("mkfifo runs");
        assert!(status.success(), "mkfifo");
    }
    let msg = load_error_within(&dir.path().join("pipe.toml"), Duration::from_secs(10));
    assert_mentions(&msg, &["pipe.toml", "a FIFO"]);
    let yaml = write(dir.path(), "pipe.yaml", b"image: pipe.pgm\nresolution: 0.05\n");
    assert_mentions(&load_error_within(&yaml, Duration::from_secs(10)), &["pipe.pgm", "a FIFO"]);
}

#[test]
fn a_directory_is_refused() {
    let dir = tempfile::tempdir().expect("tempdir");
    let folder = dir.path().join("world.toml");
    std::fs::create_dir(&folder).expect("mkdir");
    assert_mentions(&load_error(&folder), &["world.toml", "a directory"]);
}

/// A sparse file of `len` bytes (no disk blocks, zeros when read).
fn sparse(dir: &Path, name: &str, len: u64) -> PathBuf {
    let p = dir.join(name);
    std::fs::File::create(&p).and_then(|f| f.set_len(len)).expect("sparse file");
    p
}

#[test]
fn files_over_the_byte_limits_are_refused_naming_the_limit() {
    let dir = tempfile::tempdir().expect("tempdir");
    for ext in ["toml", "wld", "map"] {
        let big = sparse(dir.path(), &format!("big.{ext}"), MAX_TEXT_BYTES + 1);
        assert_mentions(&load_error(&big), &[&format!("big.{ext}"), "larger than 64 MiB"]);
    }
    let yaml = sparse(dir.path(), "big.yaml", ros::MAX_YAML_BYTES + 1);
    assert_mentions(&load_error(&yaml), &["big.yaml", "larger than 1 MiB"]);
}

#[test]
fn a_checkerboard_image_fails_fast_naming_its_box_count_and_the_limit() {
    // 8000 x 8000 pixels (within the pixel limit) of isolated occupied cells: 32 million boxes.
    let (w, h) = (8000_usize, 8000_usize);
    let mut pgm = format!("P5\n{w} {h}\n255\n").into_bytes();
    pgm.extend((0..w * h).map(|i| if (i % w + i / w) % 2 == 0 { 0_u8 } else { 255 }));
    let dir = tempfile::tempdir().expect("tempdir");
    write(dir.path(), "checker.pgm", &pgm);
    drop(pgm);
    let yaml = write(dir.path(), "checker.yaml", b"image: checker.pgm\nresolution: 0.05\n");
    let msg = load_error(&yaml);
    assert_mentions(
        &msg,
        &["checker.yaml:1:", "boxes", "32000000", &format!("the limit is {MAX_GRID_BOXES}")],
    );
}

#[test]
fn more_obstacles_than_the_limit_fail_while_the_file_is_read() {
    let dir = tempfile::tempdir().expect("tempdir");
    let wld = "0 0 1000 0\n".repeat(MAX_OBSTACLES + 1);
    let path = write(dir.path(), "many.wld", wld.as_bytes());
    let line = MAX_OBSTACLES + 1;
    assert_mentions(&load_error(&path), &[&format!("many.wld:{line}:"), "too many obstacles"]);
    let circles = vec![Obstacle::Circle { center: [0.0, 0.0], radius: 1.0 }; MAX_OBSTACLES + 1];
    let err = World::new("many", circles, None).expect_err("too many");
    let SimError::TooLarge { count, limit, .. } = err else { panic!("{err:?}") };
    assert_eq!((count, limit), ((MAX_OBSTACLES + 1) as u64, MAX_OBSTACLES as u64));
}

#[test]
fn more_segments_or_polygon_points_than_the_limits_are_refused_before_building() {
    let zigzag = |n: usize| (0..n).map(|i| [i as f64 * 0.01, (i % 2) as f64 * 0.01]).collect::<Vec<_>>();
    let wall = Obstacle::Wall { points: zigzag(MAX_SEGMENTS + 2), closed: false };
    let msg = World::new("long wall", vec![wall], None).expect_err("too many segments").to_string();
    assert_mentions(&msg, &["too many outline segments", &(MAX_SEGMENTS + 1).to_string()]);
    let polygon = Obstacle::Polygon { points: zigzag(MAX_POLYGON_POINTS + 1) };
    let msg = World::new("big polygon", vec![polygon], None).expect_err("too many points").to_string();
    assert_mentions(&msg, &[&format!("at most {MAX_POLYGON_POINTS} points")]);
}

#[test]
fn more_aria_data_points_than_the_limit_are_refused_at_their_line() {
    let dir = tempfile::tempdir().expect("tempdir");
    let mut text = String::from("2D-Map\nDATA\n");
    text.push_str(&"1 1\n".repeat(aria::MAX_DATA_POINTS + 1));
    let path = write(dir.path(), "dots.map", text.as_bytes());
    let line = aria::MAX_DATA_POINTS + 3;
    assert_mentions(&load_error(&path), &[&format!("dots.map:{line}:"), "too many DATA points"]);
}
