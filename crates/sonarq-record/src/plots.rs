//! `trajectory.png` and `learning.png`, drawn with plotters' bitmap backend.
//!
//! No system font is needed: `DejaVu Sans` (Bitstream Vera license, `assets/LICENSE`) is compiled
//! in and registered with plotters' `ab_glyph` text renderer as `sans-serif`. Figures are drawn
//! into an RGB buffer, encoded as PNG with `image`, and written atomically with
//! `sonarq_io::write_atomic`. Non-finite values are skipped (a non-finite path point
//! breaks the path there); empty inputs give a figure that says "no data".

use std::path::Path;
use std::sync::OnceLock;

use image::ImageEncoder;
use plotters::prelude::*;
use plotters::style::FontStyle;
use serde::{Deserialize, Serialize};

use crate::error::{RecordError, Result};

/// The bundled font (`DejaVu Sans` 2.37, Bitstream Vera license).
static FONT_BYTES: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
const FONT: &str = "sans-serif";

/// Registers the bundled font once per process.
fn ensure_font() -> Result<()> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED
        .get_or_init(|| plotters::style::register_font(FONT, FontStyle::Normal, FONT_BYTES).is_ok());
    if ok { Ok(()) } else { Err(RecordError::Font) }
}

/// Colour of the walls.
pub const WALL_RGB: [u8; 3] = [0, 0, 0];
/// Colour of the failure crosses.
pub const FAILURE_RGB: [u8; 3] = [220, 20, 20];
/// Colour of the movers' paths: a faint violet.
pub const MOVER_PATH_RGB: [u8; 3] = [225, 205, 245];

/// Default trajectory figure size, pixels.
pub const TRAJECTORY_SIZE_PX: (u32, u32) = (1000, 800);
/// Learning-curve figure size, pixels.
pub const LEARNING_SIZE_PX: (u32, u32) = (1000, 750);

const TITLE_BAND_PX: i32 = 44;
const BOTTOM_BAND_PX: i32 = 44;
const SIDE_MARGIN_PX: i32 = 20;
const MIN_SIZE_PX: u32 = 200;
const MAX_SIZE_PX: u32 = 4096;

/// The path's colour at fraction `t` (0 = first point, 1 = last) of the time shown: blue, then
/// green, then amber. Never red (failures) nor black (walls).
pub fn path_colour(t: f64) -> [u8; 3] {
    const STOPS: [[f64; 3]; 3] = [[40.0, 70.0, 200.0], [30.0, 160.0, 100.0], [235.0, 170.0, 20.0]];
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let (a, b, u) = if t < 0.5 { (STOPS[0], STOPS[1], t * 2.0) } else { (STOPS[1], STOPS[2], t * 2.0 - 1.0) };
    let mix = |i: usize| (a[i] + (b[i] - a[i]) * u).round() as u8;
    [mix(0), mix(1), mix(2)]
}

fn rgb([r, g, b]: [u8; 3]) -> RGBColor {
    RGBColor(r, g, b)
}

/// What `plot_trajectory` draws. All coordinates in metres, world frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrajectoryPlot<'a> {
    /// Wall segments `[x1, y1, x2, y2]`, drawn in black.
    pub segments: &'a [[f64; 4]],
    /// The robot's centre over time, oldest first, drawn coloured by time ([`path_colour`]).
    pub points: &'a [[f64; 2]],
    /// Where failures happened, drawn as red crosses.
    pub failures: &'a [[f64; 2]],
    /// Title line, e.g. `"L corridor — steps 15000–20000"`.
    pub title: &'a str,
    /// Image width, pixels (200 ..= 4096).
    pub width_px: u32,
    /// Image height, pixels (200 ..= 4096).
    pub height_px: u32,
    /// Moving obstacles' paths `[x1, y1, x2, y2]`, drawn faintly under everything else
    /// (default none; [`TrajectoryPlot::with_mover_paths`]).
    pub mover_paths: &'a [[f64; 4]],
}

impl<'a> TrajectoryPlot<'a> {
    /// A figure of the default size, [`TRAJECTORY_SIZE_PX`].
    pub fn new(
        segments: &'a [[f64; 4]],
        points: &'a [[f64; 2]],
        failures: &'a [[f64; 2]],
        title: &'a str,
    ) -> Self {
        let (width_px, height_px) = TRAJECTORY_SIZE_PX;
        Self { segments, points, failures, title, width_px, height_px, mover_paths: &[] }
    }

    /// The same figure with the movers' paths `mover_paths` drawn faintly.
    #[must_use]
    pub fn with_mover_paths(self, mover_paths: &'a [[f64; 4]]) -> Self {
        Self { mover_paths, ..self }
    }

    /// Where things land in the picture: the same mapping `plot_trajectory` uses.
    pub fn layout(&self) -> TrajectoryLayout {
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        let mut take = |x: f64, y: f64| {
            if x.is_finite() && y.is_finite() {
                lo = [lo[0].min(x), lo[1].min(y)];
                hi = [hi[0].max(x), hi[1].max(y)];
            }
        };
        for &[x1, y1, x2, y2] in self.segments {
            take(x1, y1);
            take(x2, y2);
        }
        for &[x, y] in self.points.iter().chain(self.failures) {
            take(x, y);
        }
        if lo[0] > hi[0] {
            (lo, hi) = ([-1.0, -1.0], [1.0, 1.0]);
        }
        let centre = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])];
        // At least 1 m across, and 3 % padding on each side.
        let span = [(hi[0] - lo[0]).max(1.0) * 1.06, (hi[1] - lo[1]).max(1.0) * 1.06];
        let area_x = (SIDE_MARGIN_PX, self.width_px as i32 - SIDE_MARGIN_PX);
        let area_y = (TITLE_BAND_PX, self.height_px as i32 - BOTTOM_BAND_PX);
        let area_w = f64::from((area_x.1 - area_x.0).max(1));
        let area_h = f64::from((area_y.1 - area_y.0).max(1));
        let px_per_m = (area_w / span[0]).min(area_h / span[1]);
        TrajectoryLayout {
            centre_m: centre,
            centre_px: [f64::from(area_x.0) + 0.5 * area_w, f64::from(area_y.0) + 0.5 * area_h],
            px_per_m: if px_per_m.is_finite() && px_per_m > 0.0 { px_per_m } else { 1.0 },
            area_px: [area_x.0, area_y.0, area_x.1, area_y.1],
        }
    }
}

/// The metres-to-pixels mapping of a trajectory figure: equal scale on both axes, the data
/// centred in the plot area.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrajectoryLayout {
    centre_m: [f64; 2],
    centre_px: [f64; 2],
    px_per_m: f64,
    area_px: [i32; 4],
}

impl TrajectoryLayout {
    /// Pixel (column, row) of world point `[x, y]`, metres (y grows upwards in the world and
    /// downwards in the image). Far-away points saturate instead of overflowing.
    pub fn to_pixel(&self, [x, y]: [f64; 2]) -> (i32, i32) {
        let col = self.centre_px[0] + (x - self.centre_m[0]) * self.px_per_m;
        let row = self.centre_px[1] - (y - self.centre_m[1]) * self.px_per_m;
        (col.round().clamp(-1e6, 1e6) as i32, row.round().clamp(-1e6, 1e6) as i32)
    }

    /// Pixels per metre (the same on both axes).
    pub fn px_per_m(&self) -> f64 {
        self.px_per_m
    }

    /// The plot area `[left, top, right, bottom]`, pixels.
    pub fn area_px(&self) -> [i32; 4] {
        self.area_px
    }
}

/// One point of the learning curve.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct LearningPoint {
    /// Cumulative distance driven by policy actions at the window's end, metres.
    pub distance_m: f64,
    /// Failures per 100 m driven in the window.
    pub failures_per_100m: f64,
    /// Metres driven per failure in the window.
    pub m_per_failure: f64,
}

fn check_size(field: &'static str, px: u32) -> Result<()> {
    if (MIN_SIZE_PX..=MAX_SIZE_PX).contains(&px) {
        Ok(())
    } else {
        Err(RecordError::InvalidConfig {
            field,
            value: px.to_string(),
            reason: "must be in 200 ..= 4096 pixels",
        })
    }
}

fn plot_error<E: std::fmt::Display>(path: &Path) -> impl Fn(E) -> RecordError + '_ {
    move |e| RecordError::Plot { path: path.to_path_buf(), message: e.to_string() }
}

fn save_png(path: &Path, rgb: &[u8], (w, h): (u32, u32)) -> Result<()> {
    let mut png = Vec::new();
    image::codecs::png::PngEncoder::new(&mut png)
        .write_image(rgb, w, h, image::ExtendedColorType::Rgb8)
        .map_err(|source| RecordError::Image { path: path.to_path_buf(), source })?;
    sonarq_io::write_atomic(path, &png).map_err(|e| RecordError::io(path, e))
}

/// A "nice" scale-bar length, metres: the largest of 1, 2, 5 × 10ⁿ not above `max_m`.
fn scale_bar_m(max_m: f64) -> f64 {
    let mut best = 0.01;
    for exp in -2..=5 {
        for m in [1.0, 2.0, 5.0] {
            let v = m * 10f64.powi(exp);
            if v <= max_m {
                best = v;
            }
        }
    }
    best
}

fn format_m(v: f64) -> String {
    if v >= 1.0 { format!("{v:.0} m") } else { format!("{} m", (v * 100.0).round() / 100.0) }
}

/// Draws a trajectory figure (walls, path coloured by time, failures, scale bar, title) and
/// writes it to `path` as PNG.
///
/// It draws what it is given: pass the part of the run to show (the paper's figures show the
/// last part). Equal aspect ratio; the scale bar at the bottom left is 1, 2 or 5 × 10ⁿ m long.
///
/// # Example
/// ```
/// use sonarq_record::{TrajectoryPlot, plot_trajectory};
/// let dir = tempfile::tempdir().unwrap();
/// let walls = [[0.0, 0.0, 10.0, 0.0], [10.0, 0.0, 10.0, 5.0]];
/// let path = [[1.0, 1.0], [2.0, 1.2], [3.0, 1.5]];
/// plot_trajectory(&dir.path().join("trajectory.png"), &TrajectoryPlot::new(&walls, &path, &[[3.0, 1.5]], "demo"))?;
/// # Ok::<(), sonarq_record::RecordError>(())
/// ```
pub fn plot_trajectory(path: &Path, plot: &TrajectoryPlot<'_>) -> Result<()> {
    check_size("TrajectoryPlot::width_px", plot.width_px)?;
    check_size("TrajectoryPlot::height_px", plot.height_px)?;
    ensure_font()?;
    let size = (plot.width_px, plot.height_px);
    let layout = plot.layout();
    let err = plot_error(path);
    let mut buf = vec![255u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
        root.fill(&WHITE).map_err(&err)?;
        root.draw_text(plot.title, &(FONT, 22).into_font().color(&BLACK), (SIDE_MARGIN_PX, 12))
            .map_err(&err)?;

        for &[x1, y1, x2, y2] in plot.mover_paths {
            if [x1, y1, x2, y2].iter().all(|v| v.is_finite()) {
                let line = vec![layout.to_pixel([x1, y1]), layout.to_pixel([x2, y2])];
                root.draw(&PathElement::new(line, rgb(MOVER_PATH_RGB).stroke_width(3))).map_err(&err)?;
            }
        }

        // The path: one short line per step, coloured by time; a non-finite point breaks it.
        let n = plot.points.len();
        let denom = n.saturating_sub(2).max(1) as f64;
        for (i, pair) in plot.points.windows(2).enumerate() {
            let ([a, b], true) = ([pair[0], pair[1]], pair.iter().flatten().all(|v| v.is_finite())) else {
                continue;
            };
            let colour = rgb(path_colour(i as f64 / denom));
            root.draw(&PathElement::new(
                vec![layout.to_pixel(a), layout.to_pixel(b)],
                colour.stroke_width(2),
            ))
            .map_err(&err)?;
        }
        if let [only] = plot.points
            && only.iter().all(|v| v.is_finite())
        {
            root.draw(&Circle::new(layout.to_pixel(*only), 3, rgb(path_colour(0.0)).filled()))
                .map_err(&err)?;
        }

        for &[x1, y1, x2, y2] in plot.segments {
            if [x1, y1, x2, y2].iter().all(|v| v.is_finite()) {
                let line = vec![layout.to_pixel([x1, y1]), layout.to_pixel([x2, y2])];
                root.draw(&PathElement::new(line, rgb(WALL_RGB).stroke_width(2))).map_err(&err)?;
            }
        }

        for &f in plot.failures {
            if f.iter().all(|v| v.is_finite()) {
                root.draw(&Cross::new(layout.to_pixel(f), 5, rgb(FAILURE_RGB).stroke_width(2)))
                    .map_err(&err)?;
            }
        }

        if plot.points.is_empty() && plot.segments.is_empty() && plot.failures.is_empty() {
            let [l, t, r, b] = layout.area_px();
            let style = (FONT, 24).into_font().color(&BLACK);
            root.draw_text("no data", &style, (i32::midpoint(l, r) - 40, i32::midpoint(t, b)))
                .map_err(&err)?;
        }

        // Scale bar, bottom left: at most a quarter of the shown width.
        let [left, _, right, bottom] = layout.area_px();
        let shown_m = f64::from(right - left) / layout.px_per_m();
        let bar_m = scale_bar_m(0.25 * shown_m);
        let bar_px = (bar_m * layout.px_per_m()).round() as i32;
        let y = bottom + 22;
        let black = BLACK.stroke_width(3);
        root.draw(&PathElement::new(vec![(left, y), (left + bar_px, y)], black)).map_err(&err)?;
        for x in [left, left + bar_px] {
            root.draw(&PathElement::new(vec![(x, y - 6), (x, y + 6)], BLACK.stroke_width(2)))
                .map_err(&err)?;
        }
        let label = (FONT, 16).into_font().color(&BLACK);
        root.draw_text(&format_m(bar_m), &label, (left + bar_px + 10, y - 9)).map_err(&err)?;

        // Time legend, bottom right: the ramp from "early" to "late".
        let ramp_w = 160;
        let x0 = right - ramp_w - 40;
        root.draw_text("early", &label, (x0 - 48, y - 9)).map_err(&err)?;
        for dx in 0..ramp_w {
            let colour = rgb(path_colour(f64::from(dx) / f64::from(ramp_w - 1)));
            root.draw(&PathElement::new(vec![(x0 + dx, y - 5), (x0 + dx, y + 5)], colour)).map_err(&err)?;
        }
        root.draw_text("late", &label, (x0 + ramp_w + 6, y - 9)).map_err(&err)?;
        root.present().map_err(&err)?;
    }
    save_png(path, &buf, size)
}

/// An axis tick label with as many decimals as an axis spanning `span` needs.
fn format_tick(v: f64, span: f64) -> String {
    let decimals = if span >= 20.0 {
        0
    } else if span >= 2.0 {
        1
    } else {
        2
    };
    format!("{v:.decimals$}")
}

/// One panel of the learning figure.
struct Panel {
    name: &'static str,
    value: fn(&LearningPoint) -> f64,
    colour: RGBColor,
}

/// Draws the learning curve, failures per 100 m (top) and metres per failure (bottom) against
/// the cumulative distance driven, and writes it to `path` as PNG ([`LEARNING_SIZE_PX`]).
/// Points with a non-finite coordinate are left out.
///
/// # Example
/// ```
/// use sonarq_record::{LearningPoint, plot_learning};
/// let dir = tempfile::tempdir().unwrap();
/// let curve = [
///     LearningPoint { distance_m: 50.0, failures_per_100m: 20.0, m_per_failure: 5.0 },
///     LearningPoint { distance_m: 100.0, failures_per_100m: 4.0, m_per_failure: 25.0 },
/// ];
/// plot_learning(&dir.path().join("learning.png"), &curve, "L corridor")?;
/// # Ok::<(), sonarq_record::RecordError>(())
/// ```
pub fn plot_learning(path: &Path, points: &[LearningPoint], title: &str) -> Result<()> {
    ensure_font()?;
    let size = LEARNING_SIZE_PX;
    let err = plot_error(path);
    let mut buf = vec![255u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
        root.fill(&WHITE).map_err(&err)?;
        let body = root.titled(title, (FONT, 22)).map_err(&err)?;
        let panels = body.split_evenly((2, 1));
        let series = [
            Panel {
                name: "failures per 100 m",
                value: |p| p.failures_per_100m,
                colour: RGBColor(200, 40, 40),
            },
            Panel { name: "metres per failure", value: |p| p.m_per_failure, colour: RGBColor(40, 70, 200) },
        ];
        for (panel, Panel { name, value, colour }) in panels.iter().zip(series) {
            let data: Vec<(f64, f64)> = points
                .iter()
                .map(|p| (p.distance_m, value(p)))
                .filter(|(x, y)| x.is_finite() && y.is_finite())
                .collect();
            let x_max = data.iter().map(|d| d.0).fold(0.0, f64::max).max(1.0);
            let x_min = data.iter().map(|d| d.0).fold(0.0, f64::min);
            let y_max = data.iter().map(|d| d.1).fold(0.0, f64::max);
            let y_min = data.iter().map(|d| d.1).fold(0.0, f64::min);
            let y_top = if y_max > y_min { y_max + 0.08 * (y_max - y_min) } else { y_min + 1.0 };
            let mut chart = ChartBuilder::on(panel)
                .margin(12)
                .margin_right(36)
                .x_label_area_size(40)
                .y_label_area_size(70)
                .build_cartesian_2d(x_min..x_max, y_min..y_top)
                .map_err(&err)?;
            chart
                .configure_mesh()
                .x_desc("distance driven (m)")
                .y_desc(name)
                .x_label_formatter(&|v| format_tick(*v, x_max - x_min))
                .y_label_formatter(&|v| format_tick(*v, y_top - y_min))
                .label_style((FONT, 14))
                .axis_desc_style((FONT, 16))
                .light_line_style(WHITE)
                .draw()
                .map_err(&err)?;
            if data.is_empty() {
                let style = (FONT, 20).into_font().color(&BLACK);
                let (w, h) = panel.dim_in_pixel();
                panel.draw_text("no data", &style, (w as i32 / 2 - 35, h as i32 / 2)).map_err(&err)?;
                continue;
            }
            chart.draw_series(LineSeries::new(data.iter().copied(), colour.stroke_width(2))).map_err(&err)?;
            if data.len() <= 200 {
                chart.draw_series(data.iter().map(|&p| Circle::new(p, 3, colour.filled()))).map_err(&err)?;
            }
        }
        root.present().map_err(&err)?;
    }
    save_png(path, &buf, size)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ramp_runs_blue_to_amber_and_is_never_red_or_black() {
        assert_eq!(path_colour(0.0), [40, 70, 200], "early is blue");
        assert_eq!(path_colour(1.0), [235, 170, 20], "late is amber");
        assert_eq!(path_colour(f64::NAN), path_colour(0.0), "NaN is early");
        for i in 0..=100 {
            let [r, g, b] = path_colour(f64::from(i) / 100.0);
            assert!(g >= 70, "green channel keeps it off red and black at {i}%: {r},{g},{b}");
        }
    }

    #[test]
    fn scale_bar_is_a_nice_number() {
        assert_eq!(scale_bar_m(2.6), 2.0);
        assert_eq!(scale_bar_m(7.0), 5.0);
        assert_eq!(scale_bar_m(0.3), 0.2);
        assert_eq!(scale_bar_m(0.0), 0.01, "never zero");
        assert_eq!(format_m(5.0), "5 m");
        assert_eq!(format_m(0.5), "0.5 m");
        assert_eq!(format_tick(200.0, 2000.0), "200");
        assert_eq!(format_tick(2.5, 10.0), "2.5");
        assert_eq!(format_tick(0.25, 1.0), "0.25");
    }

    #[test]
    fn layout_has_equal_scale_and_centres_the_data() {
        let walls = [[0.0, 0.0, 20.0, 0.0], [20.0, 0.0, 20.0, 10.0]];
        let plot = TrajectoryPlot::new(&walls, &[], &[], "t");
        let l = plot.layout();
        let (x0, y0) = l.to_pixel([0.0, 0.0]);
        let (x1, y1) = l.to_pixel([20.0, 10.0]);
        assert!(x1 > x0 && y1 < y0, "x right, y up");
        let sx = f64::from(x1 - x0) / 20.0;
        let sy = f64::from(y0 - y1) / 10.0;
        assert!((sx - sy).abs() < 0.2, "equal aspect: {sx} vs {sy} px/m");
        let [left, top, right, bottom] = l.area_px();
        assert!(x0 >= left && x1 <= right && y1 >= top && y0 <= bottom, "inside the plot area");
    }
}
