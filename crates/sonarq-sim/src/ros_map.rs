//! ROS `map_server` occupancy grids: a YAML file naming an image (PGM `P5`/`P2`, PPM `P6`/`P3`,
//! or PNG).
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
//! Image row 0 is the top of the map (largest y). Occupied cells — and unknown ones, by default
//! (see [`ImportOptions`]) — are merged into few rectangles (`cell_merge`) that become solid
//! boxes, rotated by the origin's yaw about the origin. With unknown cells as obstacles, the
//! unknown space beyond the image is closed off too: a wall frames the image. A grid has no start
//! pose; `Env` draws a seeded random free one.
//!
//! The YAML reader takes the flat `key: value` subset map files use (flow `[a, b]` or block
//! `- a` sequences, quotes, `#` comments); unknown keys are ignored. Images are limited to
//! [`MAX_IMAGE_PIXELS`] pixels, checked before anything is allocated.

use std::path::{Path, PathBuf};

use crate::cell_merge;
use crate::error::Result;
use crate::wld_format::{parse_error, read_text};
use crate::world::{ImportOptions, Obstacle, WorldSpec};

/// Most pixels an occupancy image may have (e.g. 8000 × 8000).
pub const MAX_IMAGE_PIXELS: u64 = 64_000_000;

/// Largest accepted image file, in bytes.
pub const MAX_IMAGE_BYTES: u64 = 1024 * 1024 * 1024;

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
    samples: Vec<u16>,
}

fn too_big(width: u64, height: u64) -> Option<String> {
    (width.saturating_mul(height) > MAX_IMAGE_PIXELS)
        .then(|| format!("the image is {width} × {height} pixels, more than the {MAX_IMAGE_PIXELS} accepted"))
}

/// Decodes a binary or ASCII PGM / PPM (`P5`, `P2`, `P6`, `P3`), maxval up to 65535.
fn decode_pnm(bytes: &[u8], label: &str) -> Result<Image> {
    #[expect(clippy::naive_bytecount, reason = "only on the error path")]
    let line_at = |pos: usize| bytes[..pos.min(bytes.len())].iter().filter(|&&b| b == b'\n').count() + 1;
    let err = |pos: usize, msg: String| parse_error(label, line_at(pos), 0, msg);
    let (channels, binary) = match bytes.get(..2) {
        Some(b"P5") => (1, true),
        Some(b"P2") => (1, false),
        Some(b"P6") => (3, true),
        Some(b"P3") => (3, false),
        _ => return Err(err(0, "not a PGM/PPM image (expected P2, P3, P5 or P6)".into())),
    };
    let mut pos = 2;
    // Reads the next unsigned decimal integer, skipping whitespace and `#` comments.
    let next_int = |pos: &mut usize, what: &str| -> Result<(u64, usize)> {
        loop {
            match bytes.get(*pos) {
                Some(b) if b.is_ascii_whitespace() => *pos += 1,
                Some(b'#') => {
                    while bytes.get(*pos).is_some_and(|&b| b != b'\n') {
                        *pos += 1;
                    }
                }
                _ => break,
            }
        }
        let start = *pos;
        let mut v: u64 = 0;
        while let Some(&b) = bytes.get(*pos).filter(|b| b.is_ascii_digit()) {
            v = v.saturating_mul(10).saturating_add(u64::from(b - b'0'));
            *pos += 1;
        }
        if *pos == start {
            let found = bytes
                .get(*pos)
                .map_or_else(|| "the end of the file".to_owned(), |b| format!("{:?}", char::from(*b)));
            return Err(err(*pos, format!("expected the {what} (a number), found {found}")));
        }
        Ok((v, start))
    };
    let (width, size_at) = next_int(&mut pos, "width")?;
    let (height, _) = next_int(&mut pos, "height")?;
    let (maxval, maxval_at) = next_int(&mut pos, "maxval")?;
    if width == 0 || height == 0 {
        return Err(err(size_at, format!("the image is empty ({width} × {height})")));
    }
    if let Some(msg) = too_big(width, height) {
        return Err(err(size_at, msg));
    }
    if maxval == 0 || maxval > 65535 {
        return Err(err(maxval_at, format!("maxval must be 1..=65535, got {maxval}")));
    }
    let count = (width * height) as usize * channels;
    let mut samples = Vec::new();
    if binary {
        pos += 1; // the single whitespace byte after maxval
        let bps = if maxval < 256 { 1 } else { 2 };
        let data = bytes.get(pos..).unwrap_or(&[]);
        if data.len() < count * bps {
            return Err(err(
                bytes.len(),
                format!(
                    "truncated: {width} × {height} pixels need {} bytes of data, found {}",
                    count * bps,
                    data.len()
                ),
            ));
        }
        samples.reserve_exact(count);
        if bps == 1 {
            samples.extend(data[..count].iter().map(|&b| u16::from(b)));
        } else {
            samples.extend(data[..count * 2].chunks_exact(2).map(|c| u16::from_be_bytes([c[0], c[1]])));
        }
    } else {
        // Every ASCII sample takes at least two bytes: check before allocating.
        if bytes.len().saturating_sub(pos) < count {
            return Err(err(
                bytes.len(),
                format!("truncated: {width} × {height} pixels need {count} samples"),
            ));
        }
        samples.reserve_exact(count);
        for _ in 0..count {
            let (v, _) = next_int(&mut pos, "next pixel value")?;
            samples.push(u16::try_from(v).unwrap_or(u16::MAX));
        }
    }
    if let Some(i) = samples.iter().position(|&s| u32::from(s) > maxval as u32) {
        return Err(err(0, format!("pixel {} has value {} above maxval {maxval}", i / channels, samples[i])));
    }
    Ok(Image {
        width: width as usize,
        height: height as usize,
        channels,
        has_alpha: false,
        maxval: maxval as u32,
        samples,
    })
}

/// Decodes a PNG (any colour type and depth, normalised to 8 bits).
fn decode_png(bytes: &[u8], label: &str) -> Result<Image> {
    let err = |msg: String| parse_error(label, 0, 0, msg);
    let mut decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    decoder.set_transformations(png::Transformations::normalize_to_color8());
    let mut reader = decoder.read_info().map_err(|e| err(format!("invalid PNG: {e}")))?;
    let (width, height) = reader.info().size();
    if let Some(msg) = too_big(u64::from(width), u64::from(height)) {
        return Err(err(msg));
    }
    let (color, _) = reader.output_color_type();
    let (channels, has_alpha) = match color {
        png::ColorType::Grayscale => (1, false),
        png::ColorType::GrayscaleAlpha => (2, true),
        png::ColorType::Rgb | png::ColorType::Indexed => (3, false),
        png::ColorType::Rgba => (4, true),
    };
    let size = reader.output_buffer_size().ok_or_else(|| err("the PNG is too large".into()))?;
    let mut buf = vec![0; size];
    let info = reader.next_frame(&mut buf).map_err(|e| err(format!("invalid PNG data: {e}")))?;
    let (w, h) = (width as usize, height as usize);
    let mut samples = Vec::with_capacity(w * h * channels);
    for row in buf.chunks(info.line_size).take(h) {
        samples.extend(row.iter().take(w * channels).map(|&b| u16::from(b)));
    }
    if samples.len() != w * h * channels {
        return Err(err("the PNG's pixel data is shorter than its size".into()));
    }
    Ok(Image { width: w, height: h, channels, has_alpha, maxval: 255, samples })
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

/// Classifies a pixel's samples as `map_server` does (see the module docs).
fn classify(px: &[u16], img: &Image, meta: &Meta) -> Cell {
    let scale = 255.0 / f64::from(img.maxval);
    let n = px.len();
    let avg_channels = if meta.mode == Mode::Trinary || !img.has_alpha { n } else { n - 1 };
    let sum: f64 = px[..avg_channels].iter().map(|&s| f64::from(s) * scale).sum();
    let mut mean = sum / avg_channels as f64;
    let transparent = img.has_alpha && px[n - 1] == 0;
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
    let text = read_text(path, label)?;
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
    let io = |source: std::io::Error| {
        err(image_entry, format!("cannot read image {}: {source}", image_path.display()))
    };
    let len = std::fs::metadata(&image_path).map_err(io)?.len();
    if len > MAX_IMAGE_BYTES {
        return Err(err(
            image_entry,
            format!("image {image_label} is {len} bytes, more than {MAX_IMAGE_BYTES}"),
        ));
    }
    let bytes = std::fs::read(&image_path).map_err(io)?;
    let img = if bytes.starts_with(b"\x89PNG") {
        decode_png(&bytes, &image_label)?
    } else {
        decode_pnm(&bytes, &image_label)?
    };
    drop(bytes);
    let meta = Meta { negate, occupied_thresh, free_thresh, mode };
    let (w, h) = (img.width, img.height);
    // Grid row 0 is the bottom: image row j is grid row h - 1 - j.
    let mut obstacle = vec![false; w * h];
    for (j, row) in img.samples.chunks_exact(w * img.channels).enumerate() {
        let gy = h - 1 - j;
        for (i, px) in row.chunks_exact(img.channels).enumerate() {
            obstacle[gy * w + i] = match classify(px, &img, &meta) {
                Cell::Occupied => true,
                Cell::Unknown => options.unknown_is_obstacle,
                Cell::Free => false,
            };
        }
    }
    drop(img);
    let (s, c) = origin[2].sin_cos();
    let to_world = |lx: f64, ly: f64| [origin[0] + c * lx - s * ly, origin[1] + s * lx + c * ly];
    let line = image_entry.line;
    let mut obstacles: Vec<(Obstacle, usize)> = cell_merge::merge_grid(w, h, &obstacle)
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
    let name = path.file_stem().map_or_else(|| label.to_owned(), |s| s.to_string_lossy().into_owned());
    Ok(WorldSpec { name, source: label.to_owned(), start: None, obstacles, points: Vec::new() })
}

/// Decodes either image kind, for tests.
#[cfg(test)]
fn decode(bytes: &[u8]) -> Result<Image> {
    if bytes.starts_with(b"\x89PNG") { decode_png(bytes, "t.png") } else { decode_pnm(bytes, "t.pgm") }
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

    #[test]
    fn pgm_headers_are_checked_before_allocating() {
        let img = decode(b"P2\n# c\n3 1\n255\n0 128 255\n").expect("valid P2");
        assert_eq!((img.width, img.height, img.samples.clone()), (3, 1, vec![0, 128, 255]));
        let img = decode(b"P5 2 1 65535\n\x01\x00\xff\xff").expect("16-bit P5");
        assert_eq!(img.samples, vec![256, 65535]);
        let msg = decode(b"P5\n1000000000 1000000000\n255\n").err().expect("huge").to_string();
        assert!(msg.contains("more than"), "{msg}");
        let msg = decode(b"P5\n4 4\n255\n\x00\x00").err().expect("truncated").to_string();
        assert!(msg.contains("truncated"), "{msg}");
        let msg = decode(b"P2\n2 1\n10\n3 11\n").err().expect("above maxval").to_string();
        assert!(msg.contains("maxval"), "{msg}");
        let msg = decode(b"P2\n2\nx\n").err().expect("bad header").to_string();
        assert!(msg.starts_with("t.pgm:3:"), "{msg}");
    }

    #[test]
    fn classification_follows_map_server() {
        let gray =
            |maxval| Image { width: 1, height: 1, channels: 1, has_alpha: false, maxval, samples: vec![] };
        let meta = |mode, negate| Meta { negate, occupied_thresh: 0.65, free_thresh: 0.196, mode };
        let img = gray(255);
        let t = meta(Mode::Trinary, false);
        assert!(classify(&[0], &img, &t) == Cell::Occupied);
        assert!(classify(&[254], &img, &t) == Cell::Free);
        assert!(classify(&[205], &img, &t) == Cell::Unknown, "ROS's unknown grey");
        assert!(classify(&[255], &img, &meta(Mode::Trinary, true)) == Cell::Occupied, "negated");
        assert!(classify(&[205], &img, &meta(Mode::Scale, false)) == Cell::Free, "partly occupied");
        assert!(classify(&[100], &img, &meta(Mode::Raw, false)) == Cell::Occupied);
        assert!(classify(&[0], &img, &meta(Mode::Raw, false)) == Cell::Free);
        assert!(classify(&[255], &img, &meta(Mode::Raw, false)) == Cell::Unknown);
        let rgba = Image { width: 1, height: 1, channels: 4, has_alpha: true, maxval: 255, samples: vec![] };
        assert!(
            classify(&[128, 128, 128, 0], &rgba, &meta(Mode::Scale, false)) == Cell::Unknown,
            "transparent"
        );
        assert!(classify(&[0, 0, 0, 255], &rgba, &meta(Mode::Scale, false)) == Cell::Occupied);
        assert!(classify(&[0], &gray(65535), &meta(Mode::Trinary, false)) == Cell::Occupied);
    }
}
