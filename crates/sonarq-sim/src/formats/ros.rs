//! ROS `map_server` occupancy grids: a YAML file naming an image (PGM `P5`/`P2`, PPM `P6`/`P3`,
//! or PNG, decoded by the `image` crate).
//!
//! ```yaml
//! image: floor.pgm          # relative to the YAML file's folder, or absolute
//! resolution: 0.05          # metres per pixel
//! origin: [-10.0, -5.0, 0.0] # pose (x, y, yaw rad) of the lower-left pixel's corner
//! negate: 0
//! occupied_thresh: 0.65
//! free_thresh: 0.196
//! mode: trinary             # or scale, raw
//! ```
//!
//! Pixel values follow ROS 1 `map_server` (`image_loader.cpp`): the mean of the colour channels
//! (alpha included in trinary mode, as there), negated when `negate` is set, gives
//! `p = (255 - mean) / 255`. Trinary: `p > occupied_thresh` is occupied, `p < free_thresh` free,
//! anything else unknown. Scale: the same, except that between the thresholds a cell is partly
//! occupied (free here: only fully occupied cells are obstacles) and a transparent pixel is
//! unknown. Raw: the (negated) mean is the cell value itself, an occupancy percentage: above
//! `occupied_thresh × 100` occupied, above 100 (255 = ROS's −1) unknown, else free.
//!
//! Samples are scaled to 0..=255 by the image's maxval (the `image` crate first scales a PNM
//! maxval other than 255 or 65535 to the full 8- or 16-bit range; a 16-bit PNG keeps its high
//! byte).
//!
//! Image row 0 is the top of the map (largest y). Occupied cells — and unknown ones, by default
//! (see [`ImportOptions`]) — are merged into few rectangles (`cell_merge`) that become solid
//! boxes, rotated by the origin's yaw about the origin. With unknown cells as obstacles, the
//! unknown space beyond the image is closed off too: a wall frames the image. With
//! `unknown_is_obstacle = false` the space beyond the image is free, no frame is drawn, and a
//! map whose free cells reach the image border is open: loading it fails (a world must be
//! closed so the robot cannot leave), unless occupied cells enclose some free space, where the
//! random poses are then drawn. A grid has no start pose; `Env` draws a seeded random free one.
//!
//! The YAML reader takes the flat `key: value` subset map files use (flow `[a, b]` or block
//! `- a` sequences, quotes, `#` comments); unknown keys are ignored. Limits: the YAML is read up
//! to [`MAX_YAML_BYTES`], the image up to [`MAX_IMAGE_BYTES`] and [`MAX_IMAGE_PIXELS`] pixels
//! (checked before the pixels are allocated), and its obstacle cells may merge into at most
//! [`MAX_GRID_BOXES`] boxes (counted without keeping them beyond that).

use std::path::{Path, PathBuf};

use image::codecs::{png::PngDecoder, pnm::PnmDecoder};
use image::{ColorType, DynamicImage, ImageDecoder, ImageError, ImageFormat};

use super::cell_merge::{self, MAX_GRID_BOXES};
use super::options::ImportOptions;
use super::text::{name_from_label, parse_error, read_text_lossy};
use crate::error::{Result, SimError};
use crate::world::{Obstacle, RayOutline, WorldSpec};

/// Most pixels an occupancy image may have (e.g. 8000 × 8000), checked before the pixels are
/// allocated.
pub const MAX_IMAGE_PIXELS: u64 = 64_000_000;

/// Largest accepted image file, in bytes.
pub const MAX_IMAGE_BYTES: u64 = 256 * 1024 * 1024;

/// Largest accepted YAML file, in bytes (a map's YAML is a few lines).
pub const MAX_YAML_BYTES: u64 = 1024 * 1024;

/// A YAML value of the subset read here: a scalar or a sequence of scalars.
#[derive(Debug, Clone)]
enum Value {
    Scalar(String),
    Seq(Vec<String>),
}

/// A YAML entry: value, 1-based line and column of the value.
#[derive(Debug, Clone)]
struct Entry {
    value: Value,
    line: usize,
    column: usize,
}

/// Strips a `#` comment (at the start or after whitespace, outside quotes).
fn strip_comment(line: &str) -> &str {
    let mut quote = None;
    let mut prev_space = true;
    for (i, c) in line.char_indices() {
        if let Some(q) = quote {
            if c == q {
                quote = None;
            }
        } else if c == '"' || c == '\'' {
            quote = Some(c);
        } else if c == '#' && prev_space {
            return &line[..i];
        }
        prev_space = c.is_whitespace();
    }
    line
}

/// Unquotes a YAML scalar.
fn unquote(s: &str) -> String {
    let s = s.trim();
    if s.len() >= 2
        && ((s.starts_with('"') && s.ends_with('"')) || (s.starts_with('\'') && s.ends_with('\'')))
    {
        s[1..s.len() - 1].to_owned()
    } else {
        s.to_owned()
    }
}

/// Parses the flat YAML mapping of a map file into `(key, entry)` pairs.
fn parse_yaml(text: &str, label: &str) -> Result<Vec<(String, Entry)>> {
    let mut out: Vec<(String, Entry)> = Vec::new();
    // The key whose value is an indented block (a `- item` sequence, or ignored nested content).
    let mut block: Option<usize> = None;
    for (index, raw) in text.lines().enumerate() {
        let line_no = index + 1;
        let line = strip_comment(raw).trim_end();
        if line.trim().is_empty() || line == "---" || line == "..." || line.starts_with('%') {
            continue;
        }
        let indent = line.len() - line.trim_start().len();
        let body = line.trim_start();
        let err = |col: usize, msg: String| parse_error(label, line_no, col, msg);
        if indent > 0 || body.starts_with("- ") || body == "-" {
            let Some(owner) = block else {
                return Err(err(indent + 1, "indented content without a key above it".into()));
            };
            if let Some(item) = body.strip_prefix('-')
                && let Some((_, entry)) = out.get_mut(owner)
            {
                match &mut entry.value {
                    Value::Seq(items) => items.push(unquote(item)),
                    Value::Scalar(s) if s.is_empty() => entry.value = Value::Seq(vec![unquote(item)]),
                    Value::Scalar(_) => {}
                }
            }
            // Other nested content belongs to a key this reader does not use: skipped.
            continue;
        }
        let Some(colon) = body.find(": ").or_else(|| body.ends_with(':').then(|| body.len() - 1)) else {
            let shown: String = body.chars().take(40).collect();
            return Err(err(1, format!("expected `key: value`, found {shown:?}")));
        };
        let key = unquote(&body[..colon]);
        let rest = body[colon + 1..].trim();
        let column = body.len() - body[colon + 1..].trim_start().len() + 1;
        if out.iter().any(|(k, _)| *k == key) {
            return Err(err(1, format!("key `{key}` appears twice")));
        }
        let value = if let Some(inner) = rest.strip_prefix('[') {
            let Some(inner) = inner.strip_suffix(']') else {
                return Err(err(
                    column,
                    format!("`{key}`: a `[` sequence must close with `]` on the same line"),
                ));
            };
            Value::Seq(if inner.trim().is_empty() {
                Vec::new()
            } else {
                inner.split(',').map(unquote).collect()
            })
        } else {
            Value::Scalar(unquote(rest))
        };
        block = rest.is_empty().then_some(out.len());
        out.push((key, Entry { value, line: line_no, column }));
    }
    Ok(out)
}

/// How pixel values become occupancy (`mode:`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    Trinary,
    Scale,
    Raw,
}

/// A decoded image: `channels` samples per pixel, row 0 at the top, values `0..=maxval`.
struct Image {
    width: usize,
    height: usize,
    channels: usize,
    has_alpha: bool,
    maxval: u32,
    samples: Samples,
}

/// An image's samples, 8 or 16 bits each.
enum Samples {
    U8(Vec<u8>),
    U16(Vec<u16>),
}

/// Decodes a PNM (PGM `P5`/`P2`, PPM `P6`/`P3`, and the other netpbm kinds) or a PNG through
/// the `image` crate, checking the size against [`MAX_IMAGE_PIXELS`] before the pixels are
/// allocated. 16-bit PNG samples keep their high byte (as ROS's loader reads them); 16-bit PNM
/// samples are kept whole.
fn decode(bytes: &[u8], label: &str) -> Result<Image> {
    let err = |line: usize, msg: String| parse_error(label, line, 0, msg);
    let cursor = std::io::Cursor::new(bytes);
    let (png, decoder): (bool, Box<dyn ImageDecoder + '_>) = match image::guess_format(bytes) {
        Ok(ImageFormat::Png) => {
            (true, Box::new(PngDecoder::new(cursor).map_err(|e| err(0, format!("invalid PNG: {e}")))?))
        }
        Ok(ImageFormat::Pnm) => {
            let line = pnm_size_line(bytes);
            (
                false,
                Box::new(PnmDecoder::new(cursor).map_err(|e| err(line, format!("invalid PGM/PPM: {e}")))?),
            )
        }
        _ => {
            return Err(err(
                0,
                "not a PGM/PPM or PNG image (expected P2, P3, P5, P6 or a PNG signature)".into(),
            ));
        }
    };
    let (width, height) = decoder.dimensions();
    let size_line = if png { 0 } else { pnm_size_line(bytes) };
    if width == 0 || height == 0 {
        return Err(err(size_line, format!("the image is empty ({width} × {height})")));
    }
    if u64::from(width) * u64::from(height) > MAX_IMAGE_PIXELS {
        return Err(err(
            size_line,
            format!("the image is {width} × {height} pixels, more than the {MAX_IMAGE_PIXELS} accepted"),
        ));
    }
    let (w, h) = (width as usize, height as usize);
    let image = DynamicImage::from_decoder(decoder).map_err(|e| match e {
        ImageError::IoError(io) if io.kind() == std::io::ErrorKind::UnexpectedEof => {
            err(0, format!("truncated: the data ends before the {w} × {h} pixels"))
        }
        other => err(0, format!("invalid image data: {other}")),
    })?;
    let (channels, has_alpha) = match image.color() {
        ColorType::L8 | ColorType::L16 => (1, false),
        ColorType::La8 | ColorType::La16 => (2, true),
        ColorType::Rgb8 | ColorType::Rgb16 => (3, false),
        ColorType::Rgba8 | ColorType::Rgba16 => (4, true),
        other => return Err(err(0, format!("unsupported pixel format {other:?}"))),
    };
    let (maxval, samples) = match image {
        DynamicImage::ImageLuma8(b) => (255, Samples::U8(b.into_raw())),
        DynamicImage::ImageLumaA8(b) => (255, Samples::U8(b.into_raw())),
        DynamicImage::ImageRgb8(b) => (255, Samples::U8(b.into_raw())),
        DynamicImage::ImageRgba8(b) => (255, Samples::U8(b.into_raw())),
        DynamicImage::ImageLuma16(b) => sixteen(png, b.into_raw()),
        DynamicImage::ImageLumaA16(b) => sixteen(png, b.into_raw()),
        DynamicImage::ImageRgb16(b) => sixteen(png, b.into_raw()),
        DynamicImage::ImageRgba16(b) => sixteen(png, b.into_raw()),
        other => return Err(err(0, format!("unsupported pixel format {:?}", other.color()))),
    };
    let len = match &samples {
        Samples::U8(v) => v.len(),
        Samples::U16(v) => v.len(),
    };
    if len != w * h * channels {
        return Err(err(0, format!("the pixel data holds {len} samples, not {w} × {h} × {channels}")));
    }
    Ok(Image { width: w, height: h, channels, has_alpha, maxval, samples })
}

/// 16-bit samples: a PNG's reduced to their high byte (maxval 255), a PNM's kept (maxval 65535).
fn sixteen(png: bool, samples: Vec<u16>) -> (u32, Samples) {
    if png {
        (255, Samples::U8(samples.iter().map(|&v| (v >> 8) as u8).collect()))
    } else {
        (65535, Samples::U16(samples))
    }
}

/// The 1-based line of a PNM header on which its width stands (after the magic number,
/// whitespace and `#` comments), for error messages.
fn pnm_size_line(bytes: &[u8]) -> usize {
    let mut line = 1;
    let mut pos = 2;
    while let Some(&b) = bytes.get(pos) {
        match b {
            b'\n' => line += 1,
            b'#' => {
                while bytes.get(pos + 1).is_some_and(|&c| c != b'\n') {
                    pos += 1;
                }
            }
            _ if b.is_ascii_whitespace() => {}
            _ => break,
        }
        pos += 1;
    }
    line
}

/// Cell states.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Cell {
    Free,
    Occupied,
    Unknown,
}

/// The map thresholds and mode, from the YAML.
struct Meta {
    negate: bool,
    occupied_thresh: f64,
    free_thresh: f64,
    mode: Mode,
}

/// Classifies a pixel's samples (of an image of `maxval` with `has_alpha`) as `map_server`
/// does (see the module docs).
fn classify<T: Copy + Into<f64>>(px: &[T], maxval: u32, has_alpha: bool, meta: &Meta) -> Cell {
    let scale = 255.0 / f64::from(maxval);
    let n = px.len();
    let avg_channels = if meta.mode == Mode::Trinary || !has_alpha { n } else { n - 1 };
    let sum: f64 = px[..avg_channels].iter().map(|&s| s.into() * scale).sum();
    let mut mean = sum / avg_channels as f64;
    let transparent = has_alpha && px[n - 1].into() == 0.0;
    if meta.negate {
        mean = 255.0 - mean;
    }
    if meta.mode == Mode::Raw {
        let value = mean.floor();
        return if value > 100.0 {
            Cell::Unknown
        } else if value > meta.occupied_thresh * 100.0 {
            Cell::Occupied
        } else {
            Cell::Free
        };
    }
    let occ = (255.0 - mean) / 255.0;
    if occ > meta.occupied_thresh {
        Cell::Occupied
    } else if occ < meta.free_thresh {
        Cell::Free
    } else if meta.mode == Mode::Trinary || transparent {
        Cell::Unknown
    } else {
        Cell::Free
    }
}

/// Reads a ROS `map_server` YAML file and its image.
#[expect(clippy::too_many_lines, reason = "the YAML fields, then the image, then the geometry, in order")]
pub(crate) fn import(path: &Path, label: &str, options: ImportOptions) -> Result<WorldSpec> {
    let text = read_text_lossy(path, MAX_YAML_BYTES)?;
    let entries = parse_yaml(&text, label)?;
    let get = |key: &str| entries.iter().find(|(k, _)| k == key).map(|(_, e)| e);
    let err = |e: &Entry, msg: String| parse_error(label, e.line, e.column, msg);
    let missing = |key: &str| parse_error(label, 0, 0, format!("the map has no `{key}:` entry"));
    let scalar = |key: &str| -> Result<Option<(&str, &Entry)>> {
        match get(key) {
            None => Ok(None),
            Some(e) => match &e.value {
                Value::Scalar(s) => Ok(Some((s.as_str(), e))),
                Value::Seq(_) => Err(err(e, format!("`{key}` must be a single value, not a sequence"))),
            },
        }
    };
    let float = |key: &str, lo: f64, hi: f64, default: Option<f64>| -> Result<f64> {
        match scalar(key)? {
            None => default.ok_or_else(|| missing(key)),
            Some((s, e)) => match s.parse::<f64>() {
                Ok(v) if (lo..=hi).contains(&v) => Ok(v),
                Ok(v) => Err(err(e, format!("`{key}` must be within [{lo}, {hi}], got {v}"))),
                Err(_) => Err(err(e, format!("`{key}`: expected a number, found {s:?}"))),
            },
        }
    };
    let resolution = float("resolution", 1e-6, 1e4, None)?;
    let occupied_thresh = float("occupied_thresh", 0.0, 1.0, Some(0.65))?;
    let free_thresh = float("free_thresh", 0.0, 1.0, Some(0.196))?;
    let negate = match scalar("negate")? {
        None => false,
        Some((s, e)) => match s.to_ascii_lowercase().as_str() {
            "0" | "false" | "no" | "off" => false,
            "1" | "true" | "yes" | "on" => true,
            _ => return Err(err(e, format!("`negate` must be 0 or 1, found {s:?}"))),
        },
    };
    let mode = match scalar("mode")? {
        None => Mode::Trinary,
        Some((s, e)) => match s.to_ascii_lowercase().as_str() {
            "trinary" => Mode::Trinary,
            "scale" => Mode::Scale,
            "raw" => Mode::Raw,
            _ => return Err(err(e, format!("`mode` must be trinary, scale or raw, found {s:?}"))),
        },
    };
    let origin = match get("origin") {
        None => [0.0; 3],
        Some(e) => {
            let Value::Seq(items) = &e.value else {
                return Err(err(e, "`origin` must be a sequence [x, y, yaw]".into()));
            };
            if !(2..=3).contains(&items.len()) {
                return Err(err(e, format!("`origin` must be [x, y, yaw], got {} values", items.len())));
            }
            let mut o = [0.0; 3];
            for (slot, s) in o.iter_mut().zip(items) {
                *slot = match s.parse::<f64>() {
                    Ok(v) if v.is_finite() && v.abs() <= 1e5 => v,
                    _ => {
                        return Err(err(
                            e,
                            format!("`origin`: expected finite numbers within ±1e5, found {s:?}"),
                        ));
                    }
                };
            }
            o
        }
    };
    let (image_name, image_entry) = scalar("image")?.ok_or_else(|| missing("image"))?;
    if image_name.is_empty() {
        return Err(err(image_entry, "`image` is empty".into()));
    }
    let image_path: PathBuf = {
        let p = Path::new(image_name);
        if p.is_absolute() { p.to_path_buf() } else { path.parent().unwrap_or(Path::new("")).join(p) }
    };
    let image_label = image_path.display().to_string();
    let bytes = sonarq_io::read_capped(&image_path, MAX_IMAGE_BYTES).map_err(|source| {
        err(image_entry, format!("cannot read image {}: {source}", image_path.display()))
    })?;
    let img = decode(&bytes, &image_label)?;
    drop(bytes);
    let meta = Meta { negate, occupied_thresh, free_thresh, mode };
    let (w, h) = (img.width, img.height);
    let obstacle = match &img.samples {
        Samples::U8(samples) => obstacle_cells(samples, &img, &meta, options.unknown_is_obstacle),
        Samples::U16(samples) => obstacle_cells(samples, &img, &meta, options.unknown_is_obstacle),
    };
    drop(img);
    let (s, c) = origin[2].sin_cos();
    let to_world = |lx: f64, ly: f64| [origin[0] + c * lx - s * ly, origin[1] + s * lx + c * ly];
    let line = image_entry.line;
    let rects = cell_merge::merge_grid(w, h, &obstacle).map_err(|count| SimError::TooLarge {
        file: label.to_owned(),
        line,
        what: format!("boxes merged from the obstacle cells of image {image_label}"),
        count: count as u64,
        limit: MAX_GRID_BOXES as u64,
    })?;
    drop(obstacle);
    let to_m = |x: i64, y: i64| to_world(x as f64 * resolution, y as f64 * resolution);
    let segments = cell_merge::outline(&rects)
        .into_iter()
        .map(|[x0, y0, x1, y1]| {
            let (a, b) = (to_m(x0, y0), to_m(x1, y1));
            [a[0], a[1], b[0], b[1]]
        })
        .collect();
    let outlines = vec![RayOutline { obstacles: 0..rects.len(), segments }];
    let mut obstacles: Vec<(Obstacle, usize)> = rects
        .into_iter()
        .map(|r| {
            let center =
                to_world((r.x0 + r.x1) as f64 / 2.0 * resolution, (r.y0 + r.y1) as f64 / 2.0 * resolution);
            let size = [(r.x1 - r.x0) as f64 * resolution, (r.y1 - r.y0) as f64 * resolution];
            (Obstacle::Box { center, size, angle_deg: origin[2].to_degrees() }, line)
        })
        .collect();
    if options.unknown_is_obstacle {
        let (wm, hm) = (w as f64 * resolution, h as f64 * resolution);
        let points = vec![to_world(0.0, 0.0), to_world(wm, 0.0), to_world(wm, hm), to_world(0.0, hm)];
        obstacles.push((Obstacle::Wall { points, closed: true }, line));
    }
    Ok(WorldSpec {
        name: name_from_label(label),
        source: label.to_owned(),
        start: None,
        obstacles,
        points: Vec::new(),
        outlines,
        movers: Vec::new(),
    })
}

/// Which cells of `img` (its `samples`) are obstacles, bottom row first (grid row 0 is the
/// bottom: image row `j` is grid row `h - 1 - j`).
fn obstacle_cells<T: Copy + Into<f64>>(
    samples: &[T],
    img: &Image,
    meta: &Meta,
    unknown_is_obstacle: bool,
) -> Vec<bool> {
    let (w, h) = (img.width, img.height);
    let mut obstacle = vec![false; w * h];
    for (j, row) in samples.chunks_exact(w * img.channels).enumerate() {
        let gy = h - 1 - j;
        for (i, px) in row.chunks_exact(img.channels).enumerate() {
            obstacle[gy * w + i] = match classify(px, img.maxval, img.has_alpha, meta) {
                Cell::Occupied => true,
                Cell::Unknown => unknown_is_obstacle,
                Cell::Free => false,
            };
        }
    }
    obstacle
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn yaml_subset_reads_flow_and_block_sequences_quotes_and_comments() {
        let text = "# map\nimage: \"a b.pgm\" # the image\nresolution: 0.05\norigin:\n  - 1.5\n  - -2\n  - 0.0\n\
                    extra:\n  nested: 1\nmode: scale\n";
        let e = parse_yaml(text, "m.yaml").expect("valid");
        let get = |k: &str| e.iter().find(|(key, _)| key == k).map(|(_, v)| v.value.clone());
        assert!(matches!(get("image"), Some(Value::Scalar(s)) if s == "a b.pgm"));
        assert!(matches!(get("origin"), Some(Value::Seq(v)) if v == ["1.5", "-2", "0.0"]));
        assert!(matches!(get("mode"), Some(Value::Scalar(s)) if s == "scale"));
        let msg = parse_yaml("image: a\nimage: b\n", "m.yaml").expect_err("duplicate").to_string();
        assert!(msg.starts_with("m.yaml:2:"), "{msg}");
        let msg = parse_yaml("origin: [1, 2\n", "m.yaml").expect_err("unclosed").to_string();
        assert!(msg.starts_with("m.yaml:1:"), "{msg}");
    }

    fn samples_u16(img: &Image) -> Vec<u16> {
        match &img.samples {
            Samples::U8(v) => v.iter().map(|&s| u16::from(s)).collect(),
            Samples::U16(v) => v.clone(),
        }
    }

    #[test]
    fn pgm_headers_are_checked_before_allocating() {
        let img = decode(b"P2\n# c\n3 1\n255\n0 128 255\n", "t.pgm").expect("valid P2");
        assert_eq!((img.width, img.height, img.maxval, samples_u16(&img)), (3, 1, 255, vec![0, 128, 255]));
        let img = decode(b"P5 2 1 65535\n\x01\x00\xff\xff", "t.pgm").expect("16-bit P5");
        assert_eq!((img.maxval, samples_u16(&img)), (65535, vec![256, 65535]));
        let msg = decode(b"P5\n# c\n1000000000 1000000000\n255\n", "t.pgm").err().expect("huge").to_string();
        assert!(msg.starts_with("t.pgm:3:") && msg.contains("more than"), "{msg}");
        let msg = decode(b"P5\n4 4\n255\n\x00\x00", "t.pgm").err().expect("truncated").to_string();
        assert!(msg.contains("truncated"), "{msg}");
        let msg = decode(b"P2\n2\nx\n", "t.pgm").err().expect("bad header").to_string();
        assert!(msg.starts_with("t.pgm:2:"), "{msg}");
        let msg = decode(b"GIF89a", "t.gif").err().expect("not an image").to_string();
        assert!(msg.contains("not a PGM/PPM or PNG"), "{msg}");
    }

    #[test]
    fn pnm_maxvals_other_than_255_are_scaled_to_the_full_range() {
        let img = decode(b"P2\n3 1\n10\n0 5 10\n", "t.pgm").expect("maxval 10");
        assert_eq!((img.maxval, samples_u16(&img)), (255, vec![0, 128, 255]));
    }

    #[test]
    fn classification_follows_map_server() {
        let meta = |mode, negate| Meta { negate, occupied_thresh: 0.65, free_thresh: 0.196, mode };
        let gray = |px: u8, meta: &Meta| classify(&[px], 255, false, meta);
        let t = meta(Mode::Trinary, false);
        assert!(gray(0, &t) == Cell::Occupied);
        assert!(gray(254, &t) == Cell::Free);
        assert!(gray(205, &t) == Cell::Unknown, "ROS's unknown grey");
        assert!(gray(255, &meta(Mode::Trinary, true)) == Cell::Occupied, "negated");
        assert!(gray(205, &meta(Mode::Scale, false)) == Cell::Free, "partly occupied");
        assert!(gray(100, &meta(Mode::Raw, false)) == Cell::Occupied);
        assert!(gray(0, &meta(Mode::Raw, false)) == Cell::Free);
        assert!(gray(255, &meta(Mode::Raw, false)) == Cell::Unknown);
        let rgba = |px: [u8; 4]| classify(&px, 255, true, &meta(Mode::Scale, false));
        assert!(rgba([128, 128, 128, 0]) == Cell::Unknown, "transparent");
        assert!(rgba([0, 0, 0, 255]) == Cell::Occupied);
        assert!(classify(&[0_u16], 65535, false, &t) == Cell::Occupied);
        assert!(classify(&[65535_u16], 65535, false, &t) == Cell::Free);
    }
}
