//! Bad input never panics: every importer (`.wld`, `.map`, ROS `.yaml` with PGM and PNG images)
//! gets truncated, garbled, huge and adversarial files, and either loads a world or returns an
//! error naming the file it could not read.

use std::path::{Path, PathBuf};

use proptest::prelude::*;
use sonarq_sim::World;

fn fixture(name: &str) -> Vec<u8> {
    std::fs::read(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(name)).expect("fixture")
}

/// Loads `bytes` as `name` (plus `extra` files beside it); an error must name a file.
fn load_checked(name: &str, bytes: &[u8], extra: &[(&str, &[u8])]) {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join(name);
    std::fs::write(&path, bytes).expect("write");
    for (n, b) in extra {
        std::fs::write(dir.path().join(n), b).expect("write");
    }
    if let Err(e) = World::load(&path) {
        let msg = e.to_string();
        let named = |p: &Path| msg.contains(&p.display().to_string());
        let names_file = named(&path) || extra.iter().any(|(n, _)| named(&dir.path().join(n)));
        assert!(names_file, "the error names no file: {msg}");
    }
}

/// Tokens that stress number parsing, keywords and sections.
fn nasty_token() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("1e308".to_owned()),
        Just("-1e308".to_owned()),
        Just("nan".to_owned()),
        Just("inf".to_owned()),
        Just("99999999999999999999999".to_owned()),
        Just("100000000".to_owned()),
        Just("-0".to_owned()),
        Just("push".to_owned()),
        Just("pop".to_owned()),
        Just("LINES".to_owned()),
        Just("DATA".to_owned()),
        Just("Cairn:".to_owned()),
        Just("Resolution:".to_owned()),
        Just("\"".to_owned()),
        Just(String::new()),
        "[ -~]{0,12}",
        any::<i64>().prop_map(|v| v.to_string()),
        any::<f64>().prop_map(|v| v.to_string()),
    ]
}

/// A fixture cut at a random point, with a random token swapped in somewhere.
fn mutated(text: Vec<u8>) -> impl Strategy<Value = Vec<u8>> {
    let len = text.len();
    (0..=len, 0..=len, nasty_token(), any::<bool>()).prop_map(move |(cut, at, token, truncate)| {
        let mut t = text.clone();
        if truncate {
            t.truncate(cut);
        }
        let at = at.min(t.len());
        t.splice(at..at, format!(" {token} ").into_bytes());
        t
    })
}

fn lines_of(tokens: &[Vec<String>]) -> Vec<u8> {
    tokens.iter().map(|l| l.join(" ")).collect::<Vec<_>>().join("\n").into_bytes()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    #[test]
    fn wld_loader_never_panics(
        mutant in mutated(fixture("room.wld")),
        garbage in proptest::collection::vec(any::<u8>(), 0..400),
        lines in proptest::collection::vec(proptest::collection::vec(nasty_token(), 0..6), 0..20),
    ) {
        load_checked("m.wld", &mutant, &[]);
        load_checked("g.wld", &garbage, &[]);
        load_checked("l.wld", &lines_of(&lines), &[]);
    }

    #[test]
    fn aria_map_loader_never_panics(
        mutant in mutated(fixture("room.map")),
        garbage in proptest::collection::vec(any::<u8>(), 0..400),
        lines in proptest::collection::vec(proptest::collection::vec(nasty_token(), 0..6), 0..20),
    ) {
        load_checked("m.map", &mutant, &[]);
        load_checked("g.map", &garbage, &[]);
        let mut text = b"2D-Map\n".to_vec();
        text.extend(lines_of(&lines));
        load_checked("l.map", &text, &[]);
    }

    #[test]
    fn ros_yaml_loader_never_panics(
        mutant in mutated(fixture("room.yaml")),
        garbage in proptest::collection::vec(any::<u8>(), 0..300),
        lines in proptest::collection::vec(proptest::collection::vec(nasty_token(), 0..4), 0..10),
    ) {
        let pgm = fixture("room.pgm");
        load_checked("m.yaml", &mutant, &[("room.pgm", &pgm)]);
        load_checked("g.yaml", &garbage, &[("room.pgm", &pgm)]);
        let mut text = b"image: room.pgm\n".to_vec();
        text.extend(lines_of(&lines).iter().map(|&b| if b == b' ' { b':' } else { b }));
        load_checked("l.yaml", &text, &[("room.pgm", &pgm)]);
    }

    #[test]
    fn pgm_and_png_decoders_never_panic(
        pgm in mutated(fixture("room.pgm")),
        ascii in mutated(fixture("room_ascii.pgm")),
        png_cut in 0usize..200,
        png_flip in (0usize..200, any::<u8>()),
        width in prop_oneof![Just(0u64), 1u64..100, Just(u64::from(u32::MAX)), Just(u64::MAX)],
        height in prop_oneof![Just(0u64), 1u64..100, Just(1_000_000_000u64)],
        maxval in prop_oneof![Just(0u64), Just(1u64), Just(255u64), Just(256u64), Just(65535u64), Just(70000u64)],
        body in proptest::collection::vec(any::<u8>(), 0..300),
    ) {
        let yaml = b"image: img\nresolution: 0.1\n";
        load_checked("a.yaml", yaml, &[("img", &pgm)]);
        load_checked("b.yaml", yaml, &[("img", &ascii)]);
        let png = fixture("room.png");
        load_checked("c.yaml", yaml, &[("img", &png[..png_cut.min(png.len())])]);
        let mut flipped = png.clone();
        let i = png_flip.0 % flipped.len();
        flipped[i] ^= png_flip.1;
        load_checked("d.yaml", yaml, &[("img", &flipped)]);
        for magic in ["P5", "P2", "P6", "P3"] {
            let mut img = format!("{magic}\n{width} {height}\n{maxval}\n").into_bytes();
            img.extend(&body);
            load_checked("e.yaml", yaml, &[("img", &img)]);
        }
    }
}
