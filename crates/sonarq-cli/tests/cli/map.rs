//! `train --map`: the map's files in the run folder, its figures in `summary.json`, and the
//! saved map read back as a world by the ROS importer.

use sonarq::LoadedWorld;

use crate::common::{eval, summary, train};

#[test]
fn train_map_writes_a_ros_map_that_loads_back_as_a_world() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    // (Both update thresholds at 0: an update after every step and recovery, countable.)
    let o = train(&[
        "--map",
        "--set",
        "map.linear_update_m=0",
        "--set",
        "map.angular_update_deg=0",
        "--steps",
        "3000",
        "--record",
        "off",
        "--quiet",
        "--out",
        &out.display().to_string(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in ["map.yaml", "map.pgm", "map.png"] {
        let len = std::fs::metadata(out.join(f)).map_or(0, |m| m.len());
        assert!(len > 0, "{f} missing or empty");
    }
    let pgm = std::fs::read(out.join("map.pgm")).unwrap();
    assert!(pgm.starts_with(b"P5\n# CREATOR: map_saver.cpp 0.050 m/pix\n"), "map_saver's header");
    let s = summary(&out);
    let map = &s["map"];
    assert_eq!(map["world"], "corridor loop");
    assert_eq!(map["odometry_noise"], false);
    assert_eq!(map["updates"].as_u64(), Some(1 + 3000 + s["failures"].as_u64().unwrap()), "{map}");
    for key in ["occupied_precision", "occupied_recall", "explored_free_fraction"] {
        let v = map[key].as_f64().unwrap_or_else(|| panic!("{key} missing: {map}"));
        assert!((0.0..=1.0).contains(&v) && v > 0.0, "{key} = {v}");
    }
    let config = std::fs::read_to_string(out.join("config.toml")).unwrap();
    assert!(config.contains("[map]\nenabled = true"), "config.toml says the run mapped");
    let csv = std::fs::read_to_string(out.join("metrics.csv")).unwrap();
    let header = csv.lines().next().unwrap_or_default();
    assert!(
        header.ends_with(",map_occupied_precision,map_occupied_recall,map_explored_free_fraction"),
        "{header}"
    );
    let world = LoadedWorld::resolve(&out.join("map.yaml").display().to_string()).expect("the map loads");
    assert!(!world.world.segments().is_empty(), "the mapped walls became obstacles");
    let b = world.world.bounds();
    assert!(b.min_x >= -0.6 && b.max_x <= 20.0 && b.max_y <= 18.5, "within the corridor's map: {b:?}");
}

#[test]
fn without_map_there_are_no_map_files_and_no_map_figures() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let o = train(&["--steps", "500", "--record", "off", "--quiet", "--out", &out.display().to_string()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!out.join("map.yaml").exists() && !out.join("map.png").exists());
    assert!(summary(&out).get("map").is_none(), "no `map` in summary.json");
}

#[test]
fn a_bad_map_key_names_it() {
    let o = train(&["--map", "--set", "map.resolution_m=0", "--steps", "10", "--print-config"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("`map.resolution_m` = 0"), "{err}");
}

#[test]
fn eval_map_maps_too() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let o = eval(&[
        "--untrained",
        "--map",
        "--steps",
        "500",
        "--record",
        "off",
        "--quiet",
        "--out",
        &out.display().to_string(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.join("map.yaml").exists() && out.join("map.png").exists());
    // The default thresholds (0.25 m, 60°): about every third step (three 0.1 m steps pass
    // 0.25 m), at most every step and recovery.
    let (updates, failures) = (summary(&out)["map"]["updates"].as_u64(), summary(&out)["failures"].as_u64());
    let (updates, failures) = (updates.unwrap(), failures.unwrap());
    assert!(updates > 500 / 4 && updates < 1 + 500 + failures, "{updates} updates, {failures} failures");
}

#[test]
fn a_recorded_map_run_logs_the_growing_map_on_slash_map_every_window() {
    use prost::Message;

    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let o = train(&["--map", "--steps", "3000", "--quiet", "--out", &out.display().to_string()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let bytes = std::fs::read(out.join("run.mcap")).unwrap();
    let grids: Vec<foxglove::messages::Grid> = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| m.unwrap())
        .filter(|m| m.channel.topic == "/map")
        .map(|m| foxglove::messages::Grid::decode(&m.data[..]).expect("a foxglove.Grid"))
        .collect();
    assert_eq!(grids.len(), 3, "one map per 1000-step window");
    let last = grids.last().unwrap();
    assert_eq!((last.frame_id.as_str(), last.cell_stride), ("world", 1));
    let occupied = |g: &foxglove::messages::Grid| g.data.split(|&b| b != 100).map(<[u8]>::len).sum::<usize>();
    assert!(occupied(&grids[0]) > 0 && occupied(last) >= occupied(&grids[0]), "the map grows");
    let map = &summary(&out)["map"];
    let (width, height) = (map["width_cells"].as_u64().unwrap(), map["height_cells"].as_u64().unwrap());
    assert_eq!(
        (u64::from(last.column_count), last.data.len() as u64),
        (width, width * height),
        "the whole grid"
    );

    let plain = dir.path().join("plain");
    let o = train(&["--steps", "1000", "--quiet", "--out", &plain.display().to_string()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary = mcap::Summary::read(&std::fs::read(plain.join("run.mcap")).unwrap()).unwrap().unwrap();
    assert!(summary.channels.values().all(|c| c.topic != "/map"), "no /map without --map");
}
