//! The worlds shipped in `worlds/`, built into the binary, and the one place a world argument
//! (a file of any supported format, or a shipped name) is resolved.

use std::path::Path;

use sonarq_sim::World;

use crate::error::Result;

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

/// Loads `spec`: an existing file (TOML or any importer's format), else a shipped world's name.
/// Returns the world and a label of where it came from.
pub fn resolve_world(spec: &str) -> Result<(World, String)> {
    let path = Path::new(spec);
    if !path.exists()
        && let Some((name, text)) = SHIPPED_WORLDS.iter().find(|(name, _)| *name == spec)
    {
        let label = format!("worlds/{name}.toml");
        return Ok((World::from_toml_str(text, &label)?, label));
    }
    Ok((World::load(path)?, spec.to_owned()))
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
            let (world, label) = resolve_world(name).unwrap();
            assert!(!world.segments().is_empty(), "{name}");
            assert_eq!(label, format!("worlds/{name}.toml"));
        }
    }

    #[test]
    fn an_unknown_name_is_a_missing_file_error() {
        let msg = resolve_world("no_such_world").unwrap_err().to_string();
        assert!(msg.contains("no_such_world"), "{msg}");
    }
}
