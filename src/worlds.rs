//! The worlds shipped in `worlds/`, built into the binary, and the one place a world argument
//! (a file of any supported format, a shipped name, or a generated world's spec
//! `gen:<kind>:<seed>[:key=value...]`) becomes a loaded [`World`] value.

use std::path::Path;
use std::sync::Arc;

use sonarq_sim::{GenKind, GenSpec, World, supported_extensions};

use crate::error::{Error, Result};

/// `(name, TOML text)` of every shipped world; `corridor` is the default.
pub const SHIPPED_WORLDS: [(&str, &str); 7] = [
    ("corridor", include_str!("../worlds/corridor.toml")),
    ("l_corridor", include_str!("../worlds/l_corridor.toml")),
    ("t_junction", include_str!("../worlds/t_junction.toml")),
    ("ring", include_str!("../worlds/ring.toml")),
    ("office", include_str!("../worlds/office.toml")),
    ("pillar_hall", include_str!("../worlds/pillar_hall.toml")),
    ("zigzag", include_str!("../worlds/zigzag.toml")),
];

/// The world `train` uses when none is given.
pub const DEFAULT_WORLD: &str = "corridor";

/// A loaded world and an unambiguous label of where it came from: `shipped:<name>` for a
/// shipped world, the canonical path of a file, the canonical spec of a generated world
/// (`gen:maze:3:width=1.4`), or the label a caller gave a world it built.
#[derive(Debug, Clone)]
pub struct LoadedWorld {
    /// The world, shared by every environment and metric of a run.
    pub world: Arc<World>,
    /// Where it came from (written to `summary.json` as `world_source`).
    pub source: String,
}

impl LoadedWorld {
    /// A world the caller built (e.g. in Python), labelled `source`.
    pub fn new(world: Arc<World>, source: impl Into<String>) -> Self {
        Self { world, source: source.into() }
    }

    /// A generated world (see [`World::generate`]), labelled with its canonical spec.
    pub fn generated(spec: &GenSpec) -> Result<Self> {
        Ok(Self::new(Arc::new(spec.generate()?), spec.to_string()))
    }

    /// Loads `spec`: a generated world's spec (`gen:<kind>:<seed>[:key=value...]`), an existing
    /// file (TOML or any importer's format), else a shipped world's name. Anything else is an
    /// error that lists the shipped names and the file formats; a family of generated worlds
    /// (`gen:<kind>:<a>..<b>`) is one too ([`Self::resolve_all`] expands it).
    pub fn resolve(spec: &str) -> Result<Self> {
        if GenSpec::is_spec(spec) {
            return Self::generated(&spec.parse()?);
        }
        let path = Path::new(spec);
        if path.exists() || path.is_symlink() {
            let world = World::load(path)?;
            let source =
                std::fs::canonicalize(path).map_or_else(|_| spec.to_owned(), |p| p.display().to_string());
            return Ok(Self::new(Arc::new(world), source));
        }
        if let Some((name, text)) = SHIPPED_WORLDS.iter().find(|(name, _)| *name == spec) {
            let source = format!("shipped:{name}");
            return Ok(Self::new(
                Arc::new(World::from_toml_str(text, &format!("worlds/{name}.toml"))?),
                source,
            ));
        }
        let has_format = path
            .extension()
            .is_some_and(|e| supported_extensions().contains(&e.to_string_lossy().to_lowercase().as_str()));
        if has_format {
            return Err(Error::Io { path: path.to_owned(), source: std::io::ErrorKind::NotFound.into() });
        }
        Err(Error::UnknownWorld {
            spec: spec.to_owned(),
            shipped: shipped_names().join(", "),
            extensions: supported_extensions().iter().map(|e| format!(".{e}")).collect::<Vec<_>>().join(", "),
            kinds: GenKind::names(),
        })
    }

    /// Loads every world `spec` names: each seed of a family of generated worlds
    /// (`gen:<kind>:<a>..<b>`, `b` excluded, or `gen:<kind>:<a>..=<b>`), else the one world of
    /// [`Self::resolve`].
    pub fn resolve_all(spec: &str) -> Result<Vec<Self>> {
        if GenSpec::is_spec(spec) {
            return GenSpec::parse_family(spec)?.iter().map(Self::generated).collect();
        }
        Ok(vec![Self::resolve(spec)?])
    }

    /// The world's short name for folder names: the shipped name, a file's stem, or a generated
    /// world's spec with every character but letters, digits, `.`, `=` and `_` made `-`
    /// (`gen-maze-3-width=1.4`).
    pub fn stem(&self) -> String {
        if GenSpec::is_spec(&self.source) {
            let safe = |c: char| c.is_ascii_alphanumeric() || matches!(c, '.' | '=' | '_');
            return self.source.chars().map(|c| if safe(c) { c } else { '-' }).collect();
        }
        let source = self.source.strip_prefix("shipped:").unwrap_or(&self.source);
        Path::new(source).file_stem().map_or_else(|| "world".into(), |s| s.to_string_lossy().into_owned())
    }
}

/// The names of the shipped worlds, for help texts and errors.
pub fn shipped_names() -> Vec<&'static str> {
    SHIPPED_WORLDS.iter().map(|(name, _)| *name).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_shipped_world_loads_by_name() {
        for name in shipped_names() {
            let loaded = LoadedWorld::resolve(name).unwrap();
            assert!(!loaded.world.segments().is_empty(), "{name}");
            assert_eq!(loaded.source, format!("shipped:{name}"));
            assert_eq!(loaded.stem(), name);
        }
    }

    #[test]
    fn an_unknown_name_lists_the_shipped_worlds_and_formats() {
        let msg = LoadedWorld::resolve("no_such_world").unwrap_err().to_string();
        assert!(msg.contains("no_such_world") && msg.contains("corridor, l_corridor"), "{msg}");
        assert!(msg.contains(".toml") && msg.contains(".yaml"), "{msg}");
        let msg = LoadedWorld::resolve("missing/floor.yaml").unwrap_err().to_string();
        assert!(msg.contains("missing/floor.yaml") && msg.to_lowercase().contains("not found"), "{msg}");
    }

    #[test]
    fn a_generated_world_is_labelled_by_its_canonical_spec_and_has_a_file_safe_stem() {
        let loaded = LoadedWorld::resolve("gen:maze:3:width=1.40").unwrap();
        assert_eq!(loaded.source, "gen:maze:3:width=1.4");
        assert_eq!(loaded.world.name(), "gen:maze:3:width=1.4");
        assert_eq!(loaded.stem(), "gen-maze-3-width=1.4");
        let msg = LoadedWorld::resolve("gen:maze:0..2").unwrap_err().to_string();
        assert!(msg.contains("several worlds"), "{msg}");
    }

    #[test]
    fn a_family_resolves_to_one_world_per_seed_and_anything_else_to_one() {
        let family = LoadedWorld::resolve_all("gen:network:4..=6").unwrap();
        let sources: Vec<&str> = family.iter().map(|w| w.source.as_str()).collect();
        assert_eq!(sources, ["gen:network:4", "gen:network:5", "gen:network:6"]);
        let one = LoadedWorld::resolve_all("corridor").unwrap();
        assert_eq!(one.len(), 1);
        let msg = LoadedWorld::resolve_all("gen:tunnel:1..3").unwrap_err().to_string();
        assert!(msg.contains("\"tunnel\"") && msg.contains("maze, rooms, hall, network"), "{msg}");
    }

    #[test]
    fn a_file_is_labelled_by_its_canonical_path() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("room.toml");
        std::fs::write(&path, SHIPPED_WORLDS[0].1).unwrap();
        let loaded = LoadedWorld::resolve(&path.display().to_string()).unwrap();
        assert_eq!(loaded.source, std::fs::canonicalize(&path).unwrap().display().to_string());
        assert_eq!(loaded.stem(), "room");
    }
}
