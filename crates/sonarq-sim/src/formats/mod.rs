//! World files: the registry of formats by file extension, and [`World::load`].
//!
//! | module | format |
//! |---|---|
//! | [`toml`] | the native TOML format (and [`toml::write`], any world back into it) |
//! | [`wld`] | Saphira / `SRIsim` `.wld` files |
//! | [`aria`] | ARIA / `MobileSim` `.map` files |
//! | [`ros`] | ROS `map_server` YAML files and their PGM / PNG images |
//! | `options` | [`ImportOptions`] |
//! | `text` | what the importers share: capped reading, line and column errors, numbers |
//! | `cell_merge` | occupied grid cells merged into few rectangles (ARIA DATA, ROS images) |
//!
//! Every file is read through `sonarq_io::read_capped`: a path that is not a regular file (a
//! directory, FIFO, socket or device, also behind a symlink) is refused before it is opened, and
//! at most a documented number of bytes is read ([`MAX_TEXT_BYTES`], [`ros::MAX_YAML_BYTES`],
//! [`ros::MAX_IMAGE_BYTES`]) whatever the file's metadata says. What a file describes is capped
//! too ([`crate::world::MAX_OBSTACLES`], [`crate::world::MAX_SEGMENTS`], [`MAX_GRID_BOXES`],
//! [`aria::MAX_DATA_POINTS`], [`ros::MAX_IMAGE_PIXELS`]); every error names the file and the
//! limit.

pub mod aria;
pub(crate) mod cell_merge;
mod options;
pub mod ros;
mod text;
pub mod toml;
pub mod wld;

use std::path::Path;

pub use cell_merge::MAX_GRID_BOXES;
pub use options::ImportOptions;
pub use text::MAX_TEXT_BYTES;

use crate::error::{Result, SimError};
use crate::world::{World, WorldSpec};

/// A world importer: reads the file at the path into a [`WorldSpec`] (the label names it in
/// errors).
type Importer = fn(&Path, &str, ImportOptions) -> Result<WorldSpec>;

/// Supported world formats, by lower-case file extension.
const FORMATS: &[(&str, Importer)] = &[
    ("toml", toml::import),
    ("wld", wld::import),
    ("map", aria::import),
    ("yaml", ros::import),
    ("yml", ros::import),
];

/// The file extensions [`World::load`] reads, lower-case, without the dot.
pub fn supported_extensions() -> Vec<&'static str> {
    FORMATS.iter().map(|(e, _)| *e).collect()
}

impl World {
    /// Loads a world file, choosing the format by its extension: `.toml` (native), `.wld`
    /// (Saphira), `.map` (ARIA / `MobileSim`), `.yaml` / `.yml` (ROS `map_server`), with default
    /// [`ImportOptions`].
    pub fn load(path: impl AsRef<Path>) -> Result<Self> {
        Self::load_with(path, ImportOptions::default())
    }

    /// [`Self::load`] with explicit import options.
    pub fn load_with(path: impl AsRef<Path>, options: ImportOptions) -> Result<Self> {
        let path = path.as_ref();
        let extension = path.extension().map(|e| e.to_string_lossy().to_lowercase()).unwrap_or_default();
        let Some((_, import)) = FORMATS.iter().find(|(ext, _)| *ext == extension) else {
            return Err(SimError::UnsupportedFormat {
                path: path.to_path_buf(),
                extension,
                supported: FORMATS.iter().map(|(e, _)| format!(".{e}")).collect::<Vec<_>>().join(", "),
            });
        };
        let label = path.display().to_string();
        Self::from_spec(import(path, &label, options)?)
    }

    /// Parses a world in the native TOML format; `source_label` names it in error messages.
    pub fn from_toml_str(text: &str, source_label: &str) -> Result<Self> {
        Self::from_spec(toml::parse(text, source_label)?)
    }

    /// The world in the native TOML format ([`toml::write`]).
    pub fn to_toml(&self) -> String {
        toml::write(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_extension_is_a_clear_error() {
        let err = World::load("maps/foo.xyz").expect_err("unsupported");
        let msg = err.to_string();
        assert!(msg.contains(".xyz") || msg.contains("\"xyz\""), "{msg}");
        assert!(msg.contains(".toml"), "{msg}");
    }
}
