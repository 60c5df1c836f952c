//! What the importers share: capped reading of world files, line and column positions, parse
//! errors, whitespace tokens and bounded number parsing.

use std::path::Path;

use crate::error::{Result, SimError};
use crate::world::{MAX_OBSTACLES, Obstacle};

/// Largest accepted text world file (`.toml`, `.wld`, `.map`), in bytes: the whole file is read
/// into memory, and so is every obstacle it describes.
pub const MAX_TEXT_BYTES: u64 = 64 * 1024 * 1024;

/// Largest accepted coordinate magnitude in a millimetre-based file (= the world's ±1e5 m).
pub(crate) const MAX_MM: f64 = 1.0e8;

/// Reads the regular file at `path`, at most `limit` bytes ([`sonarq_io::read_capped`]: a
/// directory, FIFO or device is refused before it is opened).
pub(crate) fn read_bytes(path: &Path, limit: u64) -> Result<Vec<u8>> {
    sonarq_io::read_capped(path, limit).map_err(|source| SimError::Io { path: path.to_path_buf(), source })
}

/// [`read_bytes`] as text; invalid UTF-8 is replaced (the line-based parsers then reject what
/// they cannot read, by line).
pub(crate) fn read_text_lossy(path: &Path, limit: u64) -> Result<String> {
    let bytes = read_bytes(path, limit)?;
    Ok(String::from_utf8(bytes).unwrap_or_else(|e| String::from_utf8_lossy(e.as_bytes()).into_owned()))
}

/// A parse error at a 1-based line and column.
pub(crate) fn parse_error(label: &str, line: usize, column: usize, message: impl Into<String>) -> SimError {
    SimError::Parse { file: label.to_owned(), line, column, message: message.into() }
}

/// Appends `obstacle` (read from `line` of `label`) to `obstacles`, failing once there would be
/// more than [`MAX_OBSTACLES`], so that a huge file fails while it is read.
pub(crate) fn push_obstacle(
    obstacles: &mut Vec<(Obstacle, usize)>,
    obstacle: Obstacle,
    line: usize,
    label: &str,
) -> Result<()> {
    if obstacles.len() >= MAX_OBSTACLES {
        return Err(SimError::TooLarge {
            file: label.to_owned(),
            line,
            what: "obstacles".into(),
            count: obstacles.len() as u64 + 1,
            limit: MAX_OBSTACLES as u64,
        });
    }
    obstacles.push((obstacle, line));
    Ok(())
}

/// The display name of a world read from `label`: the file stem.
pub(crate) fn name_from_label(label: &str) -> String {
    Path::new(label).file_stem().map_or_else(|| label.to_owned(), |s| s.to_string_lossy().into_owned())
}

/// Where the lines of a text start, for turning byte offsets into lines in logarithmic time.
pub(crate) struct LineIndex<'a> {
    text: &'a str,
    /// Byte offset of the start of every line after the first.
    starts: Vec<usize>,
}

impl<'a> LineIndex<'a> {
    /// Indexes `text` (one pass).
    pub(crate) fn new(text: &'a str) -> Self {
        let starts = text.bytes().enumerate().filter(|&(_, b)| b == b'\n').map(|(i, _)| i + 1).collect();
        Self { text, starts }
    }

    /// The 1-based line of byte `offset` (clamped to the text).
    pub(crate) fn line(&self, offset: usize) -> usize {
        self.starts.partition_point(|&s| s <= offset.min(self.text.len())) + 1
    }

    /// The 1-based (line, column) of byte `offset`; the column counts characters.
    pub(crate) fn line_col(&self, offset: usize) -> (usize, usize) {
        let offset = offset.min(self.text.len());
        let line = self.line(offset);
        let start = if line == 1 { 0 } else { self.starts[line - 2] };
        let before = self.text.get(start..offset).unwrap_or("");
        (line, before.chars().count() + 1)
    }
}

/// The whitespace-separated tokens of `line` with their 1-based columns (in characters).
pub(crate) fn tokens(line: &str) -> Vec<(usize, &str)> {
    let mut out = Vec::new();
    let mut start: Option<(usize, usize)> = None;
    for (column, (i, ch)) in line.char_indices().enumerate() {
        if ch.is_whitespace() {
            if let Some((s, col)) = start.take() {
                out.push((col, &line[s..i]));
            }
        } else if start.is_none() {
            start = Some((i, column + 1));
        }
    }
    if let Some((s, col)) = start {
        out.push((col, &line[s..]));
    }
    out
}

/// Parses a finite number of at most `max_abs` magnitude, for error messages naming `what`.
pub(crate) fn number(token: &str, what: &str, max_abs: f64) -> std::result::Result<f64, String> {
    match token.parse::<f64>() {
        Ok(v) if v.is_finite() && v.abs() <= max_abs => Ok(v),
        Ok(v) if v.is_finite() => Err(format!("{what} {token:?} is beyond ±{max_abs}")),
        _ => Err(format!("{what}: expected a number, found {token:?}")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_and_columns_count_from_one() {
        let t = "a\nbc\nd";
        let index = LineIndex::new(t);
        assert_eq!(index.line_col(0), (1, 1));
        assert_eq!(index.line_col(3), (2, 2));
        assert_eq!(index.line_col(5), (3, 1));
        assert_eq!(index.line_col(99), (3, 2), "clamped to the end");
        assert_eq!(index.line(2), 2, "a line starts after its newline");
        let accents = LineIndex::new("é = 1");
        assert_eq!(accents.line_col(2), (1, 2), "columns count characters, not bytes");
    }

    #[test]
    fn tokens_carry_their_character_columns() {
        assert_eq!(tokens("  ab\tcd  é x"), vec![(3, "ab"), (6, "cd"), (10, "é"), (12, "x")]);
        assert!(tokens(" \t ").is_empty());
    }

    #[test]
    fn numbers_are_finite_and_bounded() {
        assert_eq!(number("-2.5", "x", 10.0), Ok(-2.5));
        assert!(number("11", "x", 10.0).unwrap_err().contains("beyond"));
        assert!(number("nan", "x", 10.0).unwrap_err().contains("expected a number"));
        assert!(number("inf", "x", 10.0).is_err());
    }
}
