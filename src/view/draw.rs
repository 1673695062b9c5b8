//! Drawing, with plotters into SVG. A PNG is that SVG rasterised by resvg,
//! anti-aliased. Text is set in DejaVu Sans, shipped in the binary
//! (`assets/fonts/`): plotters measures it, resvg renders it, so a machine
//! without fonts draws the same picture.

use std::ops::Range;
use std::path::Path;

use plotters::coord::Shift;
use plotters::coord::ranged1d::{AsRangedCoord, Ranged, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use resvg::{tiny_skia, usvg};

use super::plot::{
    Frame, Heat, Kind, Lines, PALETTE, Scale, bar_ticks, cell_colours, edges, kind, log_tick_label,
    tick_label, viridis, write_error,
};
use super::table::ViewError;

/// DejaVu Sans (Bitstream Vera licence, `assets/fonts/DejaVuSans-LICENSE.txt`).
static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Registers the shipped font as plotters' `sans-serif` (once per process),
/// which plotters measures text with: plotters is built with its `ab_glyph`
/// text, which knows no system font, so every program of this crate that
/// draws with plotters (the figures here, criterion's reports in the
/// benches) calls this first.
pub fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
            .unwrap_or_else(|_| panic!("the shipped font parses"));
    });
}

fn draw_err(e: impl std::fmt::Display) -> ViewError {
    ViewError::Draw(e.to_string())
}

fn rgb(c: (u8, u8, u8)) -> RGBColor {
    RGBColor(c.0, c.1, c.2)
}

/// The font resolver of the rasteriser: the shipped font for every text.
struct ShippedFont;

impl usvg::FontResolver for ShippedFont {
    fn select_font(&self, _: &usvg::Font) -> Option<usvg::FontKey> {
        Some(usvg::FontKey(0))
    }

    fn select_fallback(
        &self,
        _: char,
        _: &usvg::Font,
        _: &[usvg::FontKey],
    ) -> Option<usvg::FontKey> {
        None
    }

    fn load(&self, _: usvg::FontKey) -> Option<usvg::FontData> {
        Some(usvg::FontData::new(FONT, 0))
    }
}

/// The SVG `svg` as an opaque PNG of `width` by `height`.
pub fn rasterise(svg: &str, width: u32, height: u32) -> Result<Vec<u8>, ViewError> {
    let resolvers = usvg::Resolvers {
        font: &ShippedFont,
        ..usvg::Resolvers::default()
    };
    let tree =
        usvg::Tree::from_str(svg, &usvg::Options::default(), &resolvers).map_err(draw_err)?;
    let mut pixmap = tiny_skia::Pixmap::new(width, height)
        .ok_or_else(|| ViewError::Draw(format!("no {width} x {height} image")))?;
    pixmap.fill(tiny_skia::Color::WHITE);
    resvg::render(
        &tree,
        tiny_skia::Transform::identity(),
        &mut pixmap.as_mut(),
    );
    pixmap.encode_png().map_err(draw_err)
}

/// Draws with `draw` on an SVG of `frame`'s size, and writes it into
/// `path` as its extension says: as SVG, or rasterised into PNG.
fn render(
    path: &Path,
    frame: &Frame,
    draw: impl FnOnce(&DrawingArea<SVGBackend, Shift>) -> Result<(), ViewError>,
) -> Result<(), ViewError> {
    register_font();
    let format = kind(path)?;
    let mut svg = String::new();
    {
        let root =
            SVGBackend::with_string(&mut svg, (frame.width, frame.height)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        draw(&root)?;
        root.present().map_err(draw_err)?;
    }
    let bytes = match format {
        Kind::Svg => svg.into_bytes(),
        Kind::Png => rasterise(&svg, frame.width, frame.height)?,
    };
    std::fs::write(path, bytes).map_err(|e| write_error(path, &e))
}

/// The labels plotters puts on an axis (its mesh's default).
const AXIS_LABELS: usize = 11;

/// The tick label formatter of an axis over `lo..hi`: on a linear one, the
/// decimals (or the exponent) that the step between plotters' own ticks
/// needs, so that `0.0` and `-0.0` never stand for 1e-5.
fn axis_formatter(lo: f64, hi: f64, log: bool) -> Box<dyn Fn(&f64) -> String> {
    if log {
        return Box::new(|v: &f64| log_tick_label(*v));
    }
    let ticks = RangedCoordf64::from(lo..hi).key_points(AXIS_LABELS);
    let step = match ticks.as_slice() {
        [a, b, ..] => (b - a).abs(),
        _ => (hi - lo).abs(),
    };
    Box::new(move |v: &f64| tick_label(*v, lo, hi, step))
}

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

/// Draws the runs of `lines` (one colour per curve) with a legend of
/// `labels` when there are several.
pub fn line_plot(
    lines: &Lines,
    labels: &[&str],
    frame: &Frame,
    path: &Path,
) -> Result<(), ViewError> {
    render(path, frame, |root| {
        let (x, y) = (lines.x.0..lines.x.1, lines.y.0..lines.y.1);
        match (frame.log_x, frame.log_y) {
            (false, false) => draw_lines(root, x, y, lines, labels, frame),
            (true, false) => draw_lines(root, x.log_scale(), y, lines, labels, frame),
            (false, true) => draw_lines(root, x, y.log_scale(), lines, labels, frame),
            (true, true) => draw_lines(root, x.log_scale(), y.log_scale(), lines, labels, frame),
        }
    })
}

fn draw_lines<DB: DrawingBackend, X, Y>(
    root: &DrawingArea<DB, Shift>,
    x: X,
    y: Y,
    lines: &Lines,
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
    let fx = axis_formatter(lines.x.0, lines.x.1, frame.log_x);
    let fy = axis_formatter(lines.y.0, lines.y.1, frame.log_y);
    chart
        .configure_mesh()
        .x_desc(frame.x_label.as_str())
        .y_desc(frame.y_label.as_str())
        .x_label_formatter(&*fx)
        .y_label_formatter(&*fy)
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 15))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(draw_err)?;
    for (i, curve) in lines.segs.iter().enumerate() {
        let style = ShapeStyle::from(rgb(PALETTE[i % PALETTE.len()])).stroke_width(2);
        for seg in curve {
            chart
                .draw_series(LineSeries::new(seg.iter().copied(), style))
                .map_err(draw_err)?;
        }
    }
    if labels.len() > 1 {
        legend(root, chart.plotting_area().get_pixel_range(), labels)?;
    }
    Ok(())
}

/// The legend of `labels`, in the upper right of the plotting area `area`
/// (pixels): as many entries as fit its height, the last line saying how
/// many more curves there are when they do not all fit.
fn legend<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    (xr, yr): (Range<i32>, Range<i32>),
    labels: &[&str],
) -> Result<(), ViewError> {
    let (row, pad, inset) = (18, 6, 8);
    let font = ("sans-serif", 13).into_font();
    let fit = (((yr.end - yr.start) - 2 * inset - 2 * pad) / row).max(1) as usize;
    let (shown, more) = if labels.len() <= fit {
        (labels.len(), None)
    } else {
        let shown = fit - 1;
        (shown, Some(format!("… and {} more", labels.len() - shown)))
    };
    let mut width = 0u32;
    for text in labels[..shown].iter().copied().chain(more.as_deref()) {
        width = width.max(
            root.estimate_text_size(text, &TextStyle::from(font.clone()))
                .map_err(draw_err)?
                .0,
        );
    }
    let rows = shown + usize::from(more.is_some());
    let w = width as i32 + 16 + 6 + 2 * pad;
    let h = rows as i32 * row + 2 * pad;
    let (x0, y0) = (xr.end - inset - w, yr.start + inset);
    root.draw(&Rectangle::new(
        [(x0, y0), (x0 + w, y0 + h)],
        WHITE.mix(0.85).filled(),
    ))
    .map_err(draw_err)?;
    root.draw(&Rectangle::new(
        [(x0, y0), (x0 + w, y0 + h)],
        RGBColor(200, 200, 200),
    ))
    .map_err(draw_err)?;
    let style = font.color(&BLACK).pos(Pos::new(HPos::Left, VPos::Center));
    for (k, text) in labels[..shown].iter().enumerate() {
        let y = y0 + pad + k as i32 * row;
        root.draw(&Rectangle::new(
            [
                (x0 + pad, y + row / 2 - 4),
                (x0 + pad + 16, y + row / 2 + 4),
            ],
            rgb(PALETTE[k % PALETTE.len()]).filled(),
        ))
        .map_err(draw_err)?;
        root.draw(&Text::new(
            text.to_string(),
            (x0 + pad + 22, y + row / 2),
            style.clone(),
        ))
        .map_err(draw_err)?;
    }
    if let Some(text) = more {
        let y = y0 + pad + shown as i32 * row;
        let grey = style.color(&RGBColor(90, 90, 90));
        root.draw(&Text::new(text, (x0 + pad, y + row / 2), grey))
            .map_err(draw_err)?;
    }
    Ok(())
}

/// Draws `heat` with a colour bar (numbers, on `frame.log_z`'s scale) or a
/// legend (categories) at the right, the value's label beside it.
pub fn heat_map(
    heat: &Heat,
    value_label: &str,
    frame: &Frame,
    path: &Path,
) -> Result<(), ViewError> {
    render(path, frame, |root| {
        draw_heat(root, heat, value_label, frame)
    })
}

fn draw_heat<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    heat: &Heat,
    value_label: &str,
    frame: &Frame,
) -> Result<(), ViewError> {
    let text = ("sans-serif", 13).into_font();
    let scale = Scale::of(heat.cells.iter().flatten().copied(), frame.log_z);
    let ticks: Vec<(f64, String)> = if heat.categories.is_some() || !scale.lo.is_finite() {
        Vec::new()
    } else {
        let t = bar_ticks(scale.lo, scale.hi, scale.log);
        let step = if t.len() > 1 { t[1] - t[0] } else { 1.0 };
        let ticks: Vec<f64> = if t.is_empty() {
            vec![scale.lo, scale.hi]
        } else {
            t
        };
        ticks
            .into_iter()
            .map(|v| {
                let s = if scale.log {
                    log_tick_label(v)
                } else {
                    tick_label(v, scale.lo, scale.hi, step)
                };
                (v, s)
            })
            .collect()
    };
    let text_w = |s: &str| -> Result<i32, ViewError> {
        Ok(root
            .estimate_text_size(s, &TextStyle::from(text.clone()))
            .map_err(draw_err)?
            .0 as i32)
    };
    // The strip at the right: bar, ticks and the label turned upright; or
    // the categories' swatches and names under the label.
    let bar_width = match &heat.categories {
        Some(names) => {
            let mut w = text_w(value_label)?;
            for n in names {
                w = w.max(26 + text_w(n)?);
            }
            w + 24
        }
        None => {
            let mut w = 0;
            for (_, s) in &ticks {
                w = w.max(text_w(s)?);
            }
            16 + 20 + 6 + w + 10 + 18 + 8
        }
    };
    let (main, _) = root.split_horizontally((frame.width as i32 - bar_width).max(1));
    let (ex, ey) = (edges(&heat.xs), edges(&heat.ys));
    let mut builder = chart_builder(&main, frame);
    let mut chart = builder
        .build_cartesian_2d(ex[0]..ex[ex.len() - 1], ey[0]..ey[ey.len() - 1])
        .map_err(draw_err)?;
    let fx = axis_formatter(ex[0], ex[ex.len() - 1], false);
    let fy = axis_formatter(ey[0], ey[ey.len() - 1], false);
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(frame.x_label.as_str())
        .y_desc(frame.y_label.as_str())
        .x_label_formatter(&*fx)
        .y_label_formatter(&*fy)
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 15))
        .draw()
        .map_err(draw_err)?;
    let colours = cell_colours(heat, &scale);
    let nx = heat.xs.len();
    chart
        .draw_series(colours.iter().enumerate().filter_map(|(i, c)| {
            let (ix, iy) = (i % nx, i / nx);
            Some(Rectangle::new(
                [(ex[ix], ey[iy]), (ex[ix + 1], ey[iy + 1])],
                rgb((*c)?).filled(),
            ))
        }))
        .map_err(draw_err)?;
    let (_, yr) = chart.plotting_area().get_pixel_range();
    let left = frame.width as i32 - bar_width + 16;
    let (top, bottom) = (yr.start, yr.end - 1);
    match &heat.categories {
        Some(names) => {
            let style = text.color(&BLACK).pos(Pos::new(HPos::Left, VPos::Top));
            root.draw(&Text::new(
                value_label.to_owned(),
                (left - 8, top),
                style.clone(),
            ))
            .map_err(draw_err)?;
            for (i, name) in names.iter().enumerate() {
                let y = top + 26 + 22 * i as i32;
                root.draw(&Rectangle::new(
                    [(left - 8, y), (left + 6, y + 14)],
                    rgb(PALETTE[i % PALETTE.len()]).filled(),
                ))
                .map_err(draw_err)?;
                root.draw(&Text::new(name.clone(), (left + 12, y), style.clone()))
                    .map_err(draw_err)?;
            }
        }
        None => {
            let steps = (bottom - top).max(1);
            for s in 0..=steps {
                let t = 1.0 - f64::from(s) / f64::from(steps);
                root.draw(&Rectangle::new(
                    [(left, top + s), (left + 20, top + s + 1)],
                    rgb(viridis(t)).filled(),
                ))
                .map_err(draw_err)?;
            }
            root.draw(&Rectangle::new(
                [(left, top), (left + 20, bottom + 1)],
                RGBColor(120, 120, 120),
            ))
            .map_err(draw_err)?;
            let style = text.color(&BLACK).pos(Pos::new(HPos::Left, VPos::Center));
            let mut label_x = left + 20 + 6;
            for (v, s) in &ticks {
                let y = bottom - (scale.at(*v) * f64::from(steps)).round() as i32;
                root.draw(&PathElement::new(
                    vec![(left + 20, y), (left + 24, y)],
                    BLACK,
                ))
                .map_err(draw_err)?;
                root.draw(&Text::new(s.clone(), (left + 27, y), style.clone()))
                    .map_err(draw_err)?;
                label_x = label_x.max(left + 27 + text_w(s)?);
            }
            let upright = ("sans-serif", 14)
                .into_font()
                .transform(FontTransform::Rotate270)
                .color(&BLACK)
                .pos(Pos::new(HPos::Center, VPos::Center));
            root.draw(&Text::new(
                value_label.to_owned(),
                (label_x + 16, (top + bottom) / 2),
                upright,
            ))
            .map_err(draw_err)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The rasteriser sets text in the shipped font, and a decimal point is
    /// a full stop on the baseline, not a dot at mid-height.
    #[test]
    fn text_renders_with_the_shipped_font_and_a_low_point() {
        let svg = r#"<svg xmlns="http://www.w3.org/2000/svg" width="100" height="100">
            <text x="20" y="80" font-family="sans-serif" font-size="80">.</text></svg>"#;
        let png = rasterise(svg, 100, 100).unwrap();
        let img = tiny_skia::Pixmap::decode_png(&png).unwrap();
        let dark: Vec<u32> = (0..100u32 * 100)
            .filter(|i| img.pixels()[*i as usize].red() < 128)
            .map(|i| i / 100)
            .collect();
        assert!(dark.len() > 50, "no text drawn: {} dark pixels", dark.len());
        let mean = f64::from(dark.iter().sum::<u32>()) / dark.len() as f64;
        // The baseline is at 80; a middle dot would sit near 80 - 0.3 * 80.
        assert!(
            mean > 68.0 && mean <= 80.0,
            "the point's centre at y = {mean}"
        );
    }
}
