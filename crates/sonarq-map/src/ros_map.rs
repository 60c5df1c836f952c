//! The map as ROS `map_saver` (ROS 1 `map_server`, noetic) writes it: `<stem>.pgm`, a binary
//! `P5` greyscale image, and `<stem>.yaml`, its metadata.
//!
//! The PGM's header is `P5\n# CREATOR: map_saver.cpp <resolution, %.3f> m/pix\n<width>
//! <height>\n255\n`, then one byte per cell — 254 free, 0 occupied, 205 unknown — row by row
//! from the top of the map (largest y) down, left to right. The YAML is
//!
//! ```yaml
//! image: <stem>.pgm
//! resolution: 0.050000
//! origin: [-0.500000, -0.500000, 0.000000]
//! negate: 0
//! occupied_thresh: 0.65
//! free_thresh: 0.196
//!
//! ```
//!
//! with the numbers printed as C's `%f` prints them (six decimals) and a blank line at the
//! end, exactly as `map_saver.cpp`'s `fprintf` does. `map_server` and `sonarq-sim`'s
//! `ros_map` reader load the pair as they load any saved map.

use std::path::{Path, PathBuf};

use crate::error::{MapError, Result};
use crate::grid::GridSpec;
use crate::mapper::Mapper;
use crate::occupancy::Occupancy;

/// The two files [`Mapper::write_ros_map`] wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RosMapFiles {
    /// `<dir>/<stem>.yaml`.
    pub yaml: PathBuf,
    /// `<dir>/<stem>.pgm`.
    pub pgm: PathBuf,
}

/// The PGM bytes of `cells` (one per cell of `grid`, in its cell order), as `map_saver`
/// writes them.
///
/// # Errors
/// [`MapError::Input`] when `cells` does not have one entry per cell of `grid`.
pub fn ros_pgm_bytes(grid: &GridSpec, cells: &[Occupancy]) -> Result<Vec<u8>> {
    if cells.len() != grid.len() {
        return Err(MapError::input(
            "cells",
            format!("{} cells for a grid of {} cells", cells.len(), grid.len()),
        ));
    }
    let (w, h) = (grid.width(), grid.height());
    let header = format!("P5\n# CREATOR: map_saver.cpp {:.3} m/pix\n{w} {h}\n255\n", grid.resolution_m());
    let mut bytes = Vec::with_capacity(header.len() + cells.len());
    bytes.extend_from_slice(header.as_bytes());
    for row in cells.chunks_exact(w).rev() {
        bytes.extend(row.iter().map(|c| c.pgm_value()));
    }
    Ok(bytes)
}

/// The YAML text `map_saver` writes beside `<stem>.pgm` for `grid` (origin yaw 0).
pub fn ros_yaml_text(grid: &GridSpec, stem: &str) -> String {
    let [x, y] = grid.origin();
    format!(
        "image: {stem}.pgm\nresolution: {:.6}\norigin: [{x:.6}, {y:.6}, {:.6}]\nnegate: 0\n\
         occupied_thresh: 0.65\nfree_thresh: 0.196\n\n",
        grid.resolution_m(),
        0.0,
    )
}

/// Checks that `stem` is a plain file stem: non-empty, letters, digits, `.`, `_` and `-` only,
/// not `.` or `..` (so that it names a file in the folder and stays a YAML plain scalar).
fn check_stem(stem: &str) -> Result<()> {
    let plain = stem.chars().all(|c| c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-'));
    if stem.is_empty() || !plain || stem == "." || stem == ".." {
        return Err(MapError::input(
            "stem",
            format!("{stem:?} must be non-empty and use only ASCII letters, digits, '.', '_' and '-'"),
        ));
    }
    Ok(())
}

impl Mapper {
    /// Writes `<dir>/<stem>.pgm` and then `<dir>/<stem>.yaml` as ROS `map_saver` does, each
    /// atomically ([`sonarq_io::write_atomic`]), classified with the configured thresholds
    /// (`map.occupied_thresh`, `map.free_thresh`; `map_saver`'s defaults are 0.65 and 0.25).
    /// The YAML's `image` is the PGM's name, relative to the YAML's folder.
    ///
    /// # Errors
    /// [`MapError::Input`] for a stem that is not a plain file stem, [`MapError::Io`] when a
    /// file cannot be written.
    pub fn write_ros_map(&self, dir: &Path, stem: &str) -> Result<RosMapFiles> {
        check_stem(stem)?;
        let files =
            RosMapFiles { yaml: dir.join(format!("{stem}.yaml")), pgm: dir.join(format!("{stem}.pgm")) };
        let pgm = ros_pgm_bytes(self.grid(), &self.trinary())?;
        sonarq_io::write_atomic(&files.pgm, &pgm).map_err(|e| MapError::io(&files.pgm, e))?;
        let yaml = ros_yaml_text(self.grid(), stem);
        sonarq_io::write_atomic(&files.yaml, yaml.as_bytes()).map_err(|e| MapError::io(&files.yaml, e))?;
        Ok(files)
    }
}
