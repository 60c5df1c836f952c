//! `map.png`: the map in grey levels with the true walls drawn over it.

use std::path::Path;

use image::ImageEncoder;
use image::codecs::png::PngEncoder;

use crate::error::{MapError, Result};
use crate::mapper::Mapper;
use crate::occupancy::probability;
use crate::raster::segments_mask;

/// The colour of the true walls in [`Mapper::png_bytes`] (RGB).
pub const TRUE_WALL_RGB: [u8; 3] = [230, 25, 25];
/// How much of a wall cell's pixel is [`TRUE_WALL_RGB`], the rest the map's grey.
pub const TRUE_WALL_ALPHA: f32 = 0.6;

impl Mapper {
    /// The map as an RGB PNG, one pixel per cell, the top row the top of the map (largest y):
    /// each cell grey `255 · (1 − p)` (white free, black occupied, mid-grey unknown), and the
    /// cells `true_segments` `[x1, y1, x2, y2]` (metres) pass through blended with
    /// [`TRUE_WALL_RGB`] at [`TRUE_WALL_ALPHA`] — dark red where the map found the wall, pink
    /// where it thinks the wall is free, in between where it does not know.
    ///
    /// # Errors
    /// [`MapError::Input`] for a non-finite segment, [`MapError::Image`] if encoding fails.
    pub fn png_bytes(&self, true_segments: &[[f64; 4]]) -> Result<Vec<u8>> {
        self.encode(true_segments, Path::new("map.png"))
    }

    /// Writes [`Mapper::png_bytes`] to `path` atomically ([`sonarq_io::write_atomic`]).
    ///
    /// # Errors
    /// As [`Mapper::png_bytes`], and [`MapError::Io`] when the file cannot be written.
    pub fn write_png(&self, path: &Path, true_segments: &[[f64; 4]]) -> Result<()> {
        let bytes = self.encode(true_segments, path)?;
        sonarq_io::write_atomic(path, &bytes).map_err(|e| MapError::io(path, e))
    }

    /// Renders and encodes, naming `path` in an encoding error.
    fn encode(&self, true_segments: &[[f64; 4]], path: &Path) -> Result<Vec<u8>> {
        let grid = self.grid();
        let (w, h) = (grid.width(), grid.height());
        let wall = segments_mask(grid, true_segments)?;
        let mut rgb = Vec::with_capacity(3 * grid.len());
        let rows = self.log_odds().chunks_exact(w).zip(wall.chunks_exact(w));
        for (cells, walls) in rows.rev() {
            for (&l, &is_wall) in cells.iter().zip(walls) {
                let grey = 255.0 * (1.0 - probability(l));
                let px = if is_wall {
                    TRUE_WALL_RGB.map(|c| TRUE_WALL_ALPHA * f32::from(c) + (1.0 - TRUE_WALL_ALPHA) * grey)
                } else {
                    [grey; 3]
                };
                rgb.extend(px.map(|c| c.round().clamp(0.0, 255.0) as u8));
            }
        }
        let mut out = Vec::new();
        let dims = |n: usize| u32::try_from(n).unwrap_or(u32::MAX);
        PngEncoder::new(&mut out)
            .write_image(&rgb, dims(w), dims(h), image::ExtendedColorType::Rgb8)
            .map_err(|source| MapError::Image { path: path.to_path_buf(), source })?;
        Ok(out)
    }
}
