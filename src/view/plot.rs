//! Drawing: line plots of curves and heat maps, into SVG or PNG with
//! plotters. Text is set in DejaVu Sans, shipped in the binary
//! (`assets/fonts/`), so a machine without fonts draws the same picture.

use std::path::Path;

use plotters::coord::Shift;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;

use super::select::Curve;
use super::table::ViewError;

/// DejaVu Sans (Bitstream Vera licence, `assets/fonts/DejaVuSans-LICENSE.txt`).
static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Registers the shipped font as plotters' `sans-serif` (once per process).
/// plotters is built with its `ab_glyph` text, which knows no system font:
/// every program of this crate that draws with plotters (the figures here,
/// criterion's reports in the benches) calls this first.
pub fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
            .unwrap_or_else(|_| panic!("the shipped font parses"));
    });
}

/// Colours of the curves, in order (matplotlib's tab10).
pub const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// What a figure says around its data.
#[derive(Clone, Debug)]
pub struct Frame {
    /// The title, if any.
    pub title: Option<String>,
    /// Axis labels (with units).
    pub x_label: String,
    /// See [`Frame::x_label`].
    pub y_label: String,
    /// Logarithmic axes.
    pub logx: bool,
    /// See [`Frame::logx`].
    pub logy: bool,
    /// Size in pixels.
    pub width: u32,
    /// See [`Frame::width`].
    pub height: u32,
}

/// The axis label of a column: its name and unit (`wf [rad/s]`).
pub fn label(name: &str, unit: &str) -> String {
    if unit.is_empty() {
        name.to_owned()
    } else {
        format!("{name} [{unit}]")
    }
}

fn draw_err(e: impl std::fmt::Display) -> ViewError {
    ViewError::Draw(e.to_string())
}

/// Whether a point can be drawn on these axes: finite, and positive on a
/// logarithmic one.
fn drawable(p: (f64, f64), frame: &Frame) -> bool {
    p.0.is_finite() && p.1.is_finite() && (!frame.logx || p.0 > 0.0) && (!frame.logy || p.1 > 0.0)
}

/// The runs of drawable points of a curve: what is not drawable is a gap.
pub fn segments(curve: &Curve, frame: &Frame) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut open = false;
    for &p in &curve.points {
        if drawable(p, frame) {
            if !open {
                out.push(Vec::new());
                open = true;
            }
            out.last_mut().expect("opened").push(p);
        } else {
            open = false;
        }
    }
    out
}

/// The range of the drawable values, padded a little (and made non-empty).
fn range(values: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return if log { (1.0, 10.0) } else { (0.0, 1.0) };
    }
    if log {
        if hi <= lo {
            return (lo / 2.0, hi * 2.0);
        }
        let pad = (hi / lo).powf(0.03);
        (lo / pad, hi * pad)
    } else {
        if hi <= lo {
            let d = if lo == 0.0 { 1.0 } else { lo.abs() * 0.1 };
            return (lo - d, hi + d);
        }
        let pad = (hi - lo) * 0.03;
        (lo - pad, hi + pad)
    }
}

/// Draws `curves` into `path` (`.svg` or `.png`, by its extension).
pub fn line_plot(curves: &[Curve], frame: &Frame, path: &Path) -> Result<(), ViewError> {
    register_font();
    let segs: Vec<Vec<Vec<(f64, f64)>>> = curves.iter().map(|c| segments(c, frame)).collect();
    let pts = || segs.iter().flatten().flatten();
    let (x0, x1) = range(pts().map(|p| p.0), frame.logx);
    let (y0, y1) = range(pts().map(|p| p.1), frame.logy);
    let labels: Vec<&str> = curves.iter().map(|c| c.label.as_str()).collect();
    let axes = ((x0, x1), (y0, y1));
    on_backend!(path, frame, |root| draw_lines(
        root, axes, &segs, &labels, frame
    ))
}

type Axes = ((f64, f64), (f64, f64));

fn draw_lines<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    ((x0, x1), (y0, y1)): Axes,
    segs: &[Vec<Vec<(f64, f64)>>],
    labels: &[&str],
    frame: &Frame,
) -> Result<(), ViewError> {
    root.fill(&WHITE).map_err(draw_err)?;
    match (frame.logx, frame.logy) {
        (false, false) => lines(&root, x0..x1, y0..y1, segs, labels, frame),
        (true, false) => lines(&root, (x0..x1).log_scale(), y0..y1, segs, labels, frame),
        (false, true) => lines(&root, x0..x1, (y0..y1).log_scale(), segs, labels, frame),
        (true, true) => lines(
            &root,
            (x0..x1).log_scale(),
            (y0..y1).log_scale(),
            segs,
            labels,
            frame,
        ),
    }?;
    root.present().map_err(draw_err)
}

/// Evaluates `$draw` with `$root` the drawing area, of `$frame`'s size, of
/// the backend that the extension of `$path` names (SVG or PNG): one drawing
/// function, generic over the backend, serves both formats.
macro_rules! on_backend {
    ($path:expr, $frame:expr, |$root:ident| $draw:expr) => {
        match kind($path)? {
            Kind::Svg => {
                let $root = SVGBackend::new($path, size($frame)).into_drawing_area();
                $draw
            }
            Kind::Png => {
                let $root = BitMapBackend::new($path, size($frame)).into_drawing_area();
                $draw
            }
        }
    };
}
use on_backend;

/// A chart builder on `area` with the figures' margins and label areas, and
/// `frame`'s title as its caption.
fn chart_builder<'a, 'b, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    frame: &'b Frame,
) -> ChartBuilder<'a, 'b, DB> {
    let mut builder = ChartBuilder::on(area);
    builder
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(72);
    if let Some(t) = &frame.title {
        builder.caption(t, ("sans-serif", 20));
    }
    builder
}

/// The figure formats.
enum Kind {
    Svg,
    Png,
}

/// The format the extension of `path` names.
fn kind(path: &Path) -> Result<Kind, ViewError> {
    // A temporary name ends in `.tmp.EXT`: the extension is still the last.
    match path.extension().and_then(|e| e.to_str()) {
        Some("svg") => Ok(Kind::Svg),
        Some("png") => Ok(Kind::Png),
        _ => Err(ViewError::Usage(format!(
            "-o {}: the figure's name must end in .svg or .png",
            path.display()
        ))),
    }
}

fn size(frame: &Frame) -> (u32, u32) {
    (frame.width, frame.height)
}

fn lines<DB: DrawingBackend, X, Y>(
    root: &DrawingArea<DB, Shift>,
    x: X,
    y: Y,
    segs: &[Vec<Vec<(f64, f64)>>],
    labels: &[&str],
    frame: &Frame,
) -> Result<(), ViewError>
where
    X: AsRangedCoord<Value = f64>,
    Y: AsRangedCoord<Value = f64>,
    X::CoordDescType: ValueFormatter<f64>,
    Y::CoordDescType: ValueFormatter<f64>,
{
    let mut builder = chart_builder(root, frame);
    let mut chart = builder.build_cartesian_2d(x, y).map_err(draw_err)?;
    chart
        .configure_mesh()
        .x_desc(frame.x_label.as_str())
        .y_desc(frame.y_label.as_str())
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 15))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(draw_err)?;
    for (i, (curve, label)) in segs.iter().zip(labels).enumerate() {
        let color = PALETTE[i % PALETTE.len()];
        let style = ShapeStyle::from(color).stroke_width(2);
        let mut first = true;
        for seg in curve {
            let series = chart
                .draw_series(LineSeries::new(seg.iter().copied(), style))
                .map_err(draw_err)?;
            if first && labels.len() > 1 {
                series.label(*label).legend(move |(x, y)| {
                    Rectangle::new([(x, y - 4), (x + 16, y + 4)], color.filled())
                });
            }
            first = false;
        }
    }
    if labels.len() > 1 {
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(200, 200, 200))
            .label_font(("sans-serif", 13))
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(draw_err)?;
    }
    Ok(())
}

/// The cells of a heat map: the x and y values (ascending) and each cell's
/// value (`None`: no row, null or not finite), row-major by y.
#[derive(Clone, Debug, PartialEq)]
pub struct Heat {
    /// The x values, ascending.
    pub xs: Vec<f64>,
    /// The y values, ascending.
    pub ys: Vec<f64>,
    /// `cells[iy * xs.len() + ix]`.
    pub cells: Vec<Option<f64>>,
    /// For a category column, the names its values index.
    pub categories: Option<Vec<String>>,
}

/// A colour bar's number: four significant digits.
fn short(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    if v.abs() >= 1e5 || v.abs() < 1e-3 {
        format!("{v:.3e}")
    } else {
        let digits = (3 - v.abs().log10().floor() as i32).clamp(0, 6) as usize;
        format!("{v:.digits$}")
    }
}

/// viridis at t in [0, 1], from five of its stops.
pub fn viridis(t: f64) -> RGBColor {
    const STOPS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (253.0, 231.0, 37.0),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let s = t * 4.0;
    let i = (s.floor() as usize).min(3);
    let f = s - i as f64;
    let (a, b) = (STOPS[i], STOPS[i + 1]);
    let mix = |u: f64, v: f64| (u + (v - u) * f).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// The cell edges of sorted centres: halfway between neighbours, the outer
/// ones mirrored.
fn edges(c: &[f64]) -> Vec<f64> {
    if c.len() == 1 {
        let d = if c[0] == 0.0 { 0.5 } else { c[0].abs() * 0.05 };
        return vec![c[0] - d, c[0] + d];
    }
    let mut e = Vec::with_capacity(c.len() + 1);
    e.push(c[0] - (c[1] - c[0]) / 2.0);
    for w in c.windows(2) {
        e.push((w[0] + w[1]) / 2.0);
    }
    let n = c.len();
    e.push(c[n - 1] + (c[n - 1] - c[n - 2]) / 2.0);
    e
}

/// Draws `heat` into `path`, with a colour bar (numbers) or a legend
/// (categories), the value's label as the bar's title.
pub fn heat_map(
    heat: &Heat,
    value_label: &str,
    frame: &Frame,
    path: &Path,
) -> Result<(), ViewError> {
    register_font();
    on_backend!(path, frame, |root| draw_heat(
        root,
        heat,
        value_label,
        frame
    ))
}

fn draw_heat<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    heat: &Heat,
    value_label: &str,
    frame: &Frame,
) -> Result<(), ViewError> {
    root.fill(&WHITE).map_err(draw_err)?;
    let (main, bar) = root.split_horizontally(frame.width.saturating_sub(130).max(1));
    let (ex, ey) = (edges(&heat.xs), edges(&heat.ys));
    let finite: Vec<f64> = heat.cells.iter().flatten().copied().collect();
    let (lo, hi) = finite
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let color = |v: f64| -> RGBColor {
        match &heat.categories {
            Some(_) => PALETTE[(v as usize) % PALETTE.len()],
            None if hi > lo => viridis((v - lo) / (hi - lo)),
            None => viridis(0.5),
        }
    };
    let mut builder = chart_builder(&main, frame);
    let mut chart = builder
        .build_cartesian_2d(ex[0]..ex[ex.len() - 1], ey[0]..ey[ey.len() - 1])
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(frame.x_label.as_str())
        .y_desc(frame.y_label.as_str())
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 15))
        .draw()
        .map_err(draw_err)?;
    let nx = heat.xs.len();
    chart
        .draw_series(heat.cells.iter().enumerate().filter_map(|(i, v)| {
            let v = (*v)?;
            let (ix, iy) = (i % nx, i / nx);
            Some(Rectangle::new(
                [(ex[ix], ey[iy]), (ex[ix + 1], ey[iy + 1])],
                color(v).filled(),
            ))
        }))
        .map_err(draw_err)?;
    // The colour bar, or the categories' legend.
    let text = ("sans-serif", 13).into_font();
    bar.draw(&Text::new(value_label.to_owned(), (6, 14), text.clone()))
        .map_err(draw_err)?;
    match &heat.categories {
        Some(names) => {
            for (i, name) in names.iter().enumerate() {
                let y = 40 + 22 * i as i32;
                bar.draw(&Rectangle::new(
                    [(6, y), (20, y + 14)],
                    PALETTE[i % PALETTE.len()].filled(),
                ))
                .map_err(draw_err)?;
                bar.draw(&Text::new(name.clone(), (26, y), text.clone()))
                    .map_err(draw_err)?;
            }
        }
        None => {
            let (top, bottom) = (40i32, frame.height as i32 - 60);
            let steps = (bottom - top).max(1);
            for s in 0..steps {
                let t = 1.0 - f64::from(s) / f64::from(steps);
                bar.draw(&Rectangle::new(
                    [(6, top + s), (26, top + s + 1)],
                    viridis(t).filled(),
                ))
                .map_err(draw_err)?;
            }
            if lo.is_finite() {
                for (v, y) in [(hi, top), (lo, bottom)] {
                    bar.draw(&Text::new(short(v), (32, y - 6), text.clone()))
                        .map_err(draw_err)?;
                }
            }
        }
    }
    root.present().map_err(draw_err)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaps_split_curves_and_log_axes_drop_what_they_cannot_show() {
        let frame = Frame {
            title: None,
            x_label: String::new(),
            y_label: String::new(),
            logx: false,
            logy: true,
            width: 100,
            height: 100,
        };
        let curve = Curve {
            label: "a".into(),
            y: "a".into(),
            by: None,
            points: vec![
                (0.0, 1.0),
                (1.0, 2.0),
                (2.0, f64::INFINITY),
                (3.0, 3.0),
                (4.0, 0.0),
                (5.0, f64::NAN),
                (6.0, 4.0),
            ],
        };
        assert_eq!(
            segments(&curve, &frame),
            vec![
                vec![(0.0, 1.0), (1.0, 2.0)],
                vec![(3.0, 3.0)],
                vec![(6.0, 4.0)]
            ]
        );
    }

    #[test]
    fn viridis_runs_from_purple_to_yellow() {
        assert_eq!(viridis(0.0), RGBColor(68, 1, 84));
        assert_eq!(viridis(1.0), RGBColor(253, 231, 37));
        assert_eq!(viridis(0.5), RGBColor(33, 145, 140));
        assert_eq!(edges(&[1.0, 2.0, 4.0]), vec![0.5, 1.5, 3.0, 5.0]);
        assert_eq!(short(174.442259083), "174.4");
        assert_eq!(short(6.42133656), "6.421");
        assert_eq!(short(0.0), "0");
        assert_eq!(short(1.5e-6), "1.500e-6");
    }
}
