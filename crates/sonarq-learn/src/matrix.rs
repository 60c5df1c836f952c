//! Matrices as lists of rows, the way checkpoints and callers hand them over, checked for shape
//! and finiteness in one place and stored flat (row-major) once they pass.
//!
//! [`Rows`] is what a checkpoint's matrix deserialises into: the numbers stream into one flat
//! vector as they are parsed (no vector per row), and a ragged row is remembered rather than
//! refused, so that the shape check can name the matrix. [`RowsOf`] writes a flat matrix back as
//! rows, borrowing it.

use std::fmt;

use serde::de::{DeserializeSeed, SeqAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::error::{LearnError, Result};

/// A matrix read as a list of rows, stored flat; unchecked until [`Rows::checked`].
#[derive(Debug, Default)]
pub(crate) struct Rows {
    /// Every number, row after row.
    data: Vec<f64>,
    /// How many rows were read.
    len: usize,
    /// The length of the first row.
    width: usize,
    /// The length of the first row whose length differs from the first's.
    ragged: Option<usize>,
}

impl Rows {
    /// Rows copied from `rows`, without any check.
    pub(crate) fn from_vecs(rows: &[Vec<f64>]) -> Self {
        let mut out = Self::default();
        for row in rows {
            out.data.extend_from_slice(row);
            out.push_len(row.len());
        }
        out
    }

    /// Counts one more row of `len` numbers (already appended to `data`).
    fn push_len(&mut self, len: usize) {
        if self.len == 0 {
            self.width = len;
        } else if len != self.width && self.ragged.is_none() {
            self.ragged = Some(len);
        }
        self.len += 1;
    }

    /// The number of rows.
    pub(crate) fn n_rows(&self) -> usize {
        self.len
    }

    /// The flat data, row-major, once the shape is `expected` (rows, columns) and every entry is
    /// finite; the error names `what`.
    pub(crate) fn checked(self, what: &'static str, expected: (usize, usize)) -> Result<Vec<f64>> {
        let got_cols = self.ragged.unwrap_or(self.width);
        let rows_ok = self.len == expected.0;
        let cols_ok = self.len == 0 || (self.ragged.is_none() && self.width == expected.1);
        if !(rows_ok && cols_ok) {
            return Err(LearnError::Shape { what, expected, got: (self.len, got_cols) });
        }
        if let Some(i) = self.data.iter().position(|v| !v.is_finite()) {
            let (row, col) = (i / self.width, i % self.width);
            return Err(LearnError::NonFiniteEntry { what, row, col, value: self.data[i] });
        }
        Ok(self.data)
    }
}

/// Appends one row's numbers to the flat data; its value is the row's length.
struct RowSeed<'a>(&'a mut Vec<f64>);

impl<'de> DeserializeSeed<'de> for RowSeed<'_> {
    type Value = usize;

    fn deserialize<D: Deserializer<'de>>(self, deserializer: D) -> Result<usize, D::Error> {
        deserializer.deserialize_seq(self)
    }
}

impl<'de> Visitor<'de> for RowSeed<'_> {
    type Value = usize;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a row of numbers")
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<usize, A::Error> {
        let mut len = 0;
        while let Some(v) = seq.next_element::<f64>()? {
            self.0.push(v);
            len += 1;
        }
        Ok(len)
    }
}

/// Streams rows into a [`Rows`].
struct RowsVisitor;

impl<'de> Visitor<'de> for RowsVisitor {
    type Value = Rows;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a list of rows of numbers")
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Rows, A::Error> {
        let mut rows = Rows::default();
        while let Some(len) = seq.next_element_seed(RowSeed(&mut rows.data))? {
            rows.push_len(len);
        }
        Ok(rows)
    }
}

impl<'de> Deserialize<'de> for Rows {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        deserializer.deserialize_seq(RowsVisitor)
    }
}

/// A flat, row-major matrix written as a list of rows of `n_cols` numbers.
pub(crate) struct RowsOf<'a> {
    /// The numbers, row after row.
    pub data: &'a [f64],
    /// Numbers per row (≥ 1).
    pub n_cols: usize,
}

impl Serialize for RowsOf<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_seq(self.data.chunks(self.n_cols.max(1)))
    }
}

/// Copies `rows` into one flat, row-major vector once their shape is `expected` and every entry
/// is finite; the error names `what`.
pub(crate) fn flat_rows(what: &'static str, rows: &[Vec<f64>], expected: (usize, usize)) -> Result<Vec<f64>> {
    // The shape from the lengths alone, before anything is copied.
    let ragged = rows.iter().map(Vec::len).find(|&len| len != expected.1);
    if rows.len() != expected.0 || ragged.is_some() {
        let got_cols = ragged.unwrap_or_else(|| rows.first().map_or(0, Vec::len));
        return Err(LearnError::Shape { what, expected, got: (rows.len(), got_cols) });
    }
    Rows::from_vecs(rows).checked(what, expected)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Rows {
        serde_json::from_str(text).unwrap()
    }

    #[test]
    fn rows_stream_flat_and_round_trip() {
        let rows = parse("[[1, 2.5], [3, -4]]");
        assert_eq!(rows.n_rows(), 2);
        let data = rows.checked("m", (2, 2)).unwrap();
        assert_eq!(data, vec![1.0, 2.5, 3.0, -4.0]);
        let text = serde_json::to_string(&RowsOf { data: &data, n_cols: 2 }).unwrap();
        assert_eq!(text, "[[1.0,2.5],[3.0,-4.0]]");
        assert_eq!(serde_json::to_string(&RowsOf { data: &[], n_cols: 3 }).unwrap(), "[]");
    }

    #[test]
    fn shape_errors_name_the_matrix_and_what_was_found() {
        let err = parse("[[1, 2], [3]]").checked("q", (2, 2)).unwrap_err();
        assert!(matches!(err, LearnError::Shape { what: "q", expected: (2, 2), got: (2, 1) }), "{err}");
        let err = parse("[[1, 2]]").checked("q", (2, 2)).unwrap_err();
        assert!(matches!(err, LearnError::Shape { got: (1, 2), .. }), "{err}");
        let err = parse("[[1, 2, 3], [1, 2, 3]]").checked("w", (2, 2)).unwrap_err();
        assert!(matches!(err, LearnError::Shape { got: (2, 3), .. }), "{err}");
        let err = parse("[]").checked("w", (1, 8)).unwrap_err();
        assert!(matches!(err, LearnError::Shape { got: (0, 0), .. }), "{err}");
        parse("[]").checked("w", (0, 8)).unwrap();
        assert!(serde_json::from_str::<Rows>("[[1, \"a\"]]").is_err(), "numbers only");
        assert!(serde_json::from_str::<Rows>("[1, 2]").is_err(), "rows are lists");
    }

    #[test]
    fn vectors_are_checked_before_they_are_copied() {
        let rows = vec![vec![1.0, 0.0], vec![f64::NAN, 1.0]];
        let err = flat_rows("weights", &rows, (2, 2)).unwrap_err();
        assert!(matches!(err, LearnError::NonFiniteEntry { what: "weights", row: 1, col: 0, .. }), "{err}");
        let err = flat_rows("weights", &rows, (3, 2)).unwrap_err();
        assert!(matches!(err, LearnError::Shape { got: (2, 2), .. }), "{err}");
        let err = flat_rows("weights", &[vec![1.0, 0.0], vec![1.0]], (2, 2)).unwrap_err();
        assert!(matches!(err, LearnError::Shape { got: (2, 1), .. }), "{err}");
        assert_eq!(flat_rows("q", &[vec![1.0], vec![2.0]], (2, 1)).unwrap(), vec![1.0, 2.0]);
    }
}
