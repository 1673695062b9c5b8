//! What a figure shows, apart from how it is drawn: the frame (labels, log
//! axes, limits, size), the runs of a curve that can be drawn and their
//! clipping to the limits, the axis ranges, the tick and colour-bar
//! numbers, and the check of the figure's path. The drawing itself (with
//! plotters, PNG rasterised with resvg) is the `draw` module, built with
//! the `plot` feature.

use std::path::{Path, PathBuf};

use super::select::Curve;
use super::table::ViewError;

#[cfg(all(feature = "plot", feature = "internals"))]
pub use super::draw::register_font;

/// Colours of the curves, in order (matplotlib's tab10), as (r, g, b).
pub const PALETTE: [(u8, u8, u8); 10] = [
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (127, 127, 127),
    (188, 189, 34),
    (23, 190, 207),
];

/// What a figure says around its data.
#[derive(Clone, Debug, Default)]
pub struct Frame {
    /// The title, if any.
    pub title: Option<String>,
    /// Axis labels (with units).
    pub x_label: String,
    /// See [`Frame::x_label`].
    pub y_label: String,
    /// A logarithmic x axis.
    pub log_x: bool,
    /// A logarithmic y axis.
    pub log_y: bool,
    /// A logarithmic colour scale (heat maps).
    pub log_z: bool,
    /// The x axis's range, instead of the data's.
    pub x_lim: Option<(f64, f64)>,
    /// The y axis's range, instead of the data's; what lies outside is
    /// clipped at the frame.
    pub y_lim: Option<(f64, f64)>,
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

/// Parses an axis range `LO,HI` (`--ylim 0,1.5`): two finite numbers, LO
/// below HI.
pub fn parse_limits(s: &str) -> Result<(f64, f64), String> {
    let bad = || format!("{s}: give LO,HI, two numbers with LO < HI (as 0,1.5 or 1e-6,1e-3)");
    let (lo, hi) = s.split_once(',').ok_or_else(bad)?;
    let num = |v: &str| v.trim().parse::<f64>().ok().filter(|x| x.is_finite());
    match (num(lo), num(hi)) {
        (Some(lo), Some(hi)) if lo < hi => Ok((lo, hi)),
        _ => Err(bad()),
    }
}

/// Whether a point can be drawn on these axes: finite, and positive on a
/// logarithmic one.
fn drawable(p: (f64, f64), frame: &Frame) -> bool {
    p.0.is_finite() && p.1.is_finite() && (!frame.log_x || p.0 > 0.0) && (!frame.log_y || p.1 > 0.0)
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

/// An axis coordinate as drawn: log10 on a logarithmic axis.
fn fwd(v: f64, log: bool) -> f64 {
    if log { v.log10() } else { v }
}

fn back(v: f64, log: bool) -> f64 {
    if log { 10f64.powf(v) } else { v }
}

/// Clips the runs `segs` to the box `x` by `y` (in data units, on axes
/// logarithmic as `log`): a line that leaves the box ends where it crosses
/// the edge, and starts again where it comes back.
pub fn clip(
    segs: &[Vec<(f64, f64)>],
    x: (f64, f64),
    y: (f64, f64),
    log: (bool, bool),
) -> Vec<Vec<(f64, f64)>> {
    let t = |p: (f64, f64)| (fwd(p.0, log.0), fwd(p.1, log.1));
    let (x0, x1) = (fwd(x.0, log.0), fwd(x.1, log.0));
    let (y0, y1) = (fwd(y.0, log.1), fwd(y.1, log.1));
    let inside = |p: (f64, f64)| p.0 >= x0 && p.0 <= x1 && p.1 >= y0 && p.1 <= y1;
    let untransform = |p: (f64, f64)| (back(p.0, log.0), back(p.1, log.1));
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    for seg in segs {
        let mut run: Vec<(f64, f64)> = Vec::new();
        let pts: Vec<(f64, f64)> = seg.iter().map(|&p| t(p)).collect();
        if pts.len() == 1 {
            if inside(pts[0]) {
                out.push(vec![seg[0]]);
            }
            continue;
        }
        for w in pts.windows(2) {
            let (a, b) = (w[0], w[1]);
            // Liang-Barsky: the part of a..b inside the box, as t0..t1.
            let (dx, dy) = (b.0 - a.0, b.1 - a.1);
            let (mut t0, mut t1) = (0.0f64, 1.0f64);
            let mut visible = true;
            for (p, q) in [
                (-dx, a.0 - x0),
                (dx, x1 - a.0),
                (-dy, a.1 - y0),
                (dy, y1 - a.1),
            ] {
                if p == 0.0 {
                    if q < 0.0 {
                        visible = false;
                    }
                } else {
                    let r = q / p;
                    if p < 0.0 {
                        t0 = t0.max(r);
                    } else {
                        t1 = t1.min(r);
                    }
                }
            }
            if !visible || t0 > t1 {
                if !run.is_empty() {
                    out.push(std::mem::take(&mut run));
                }
                continue;
            }
            let at = |s: f64| (a.0 + s * dx, a.1 + s * dy);
            let (p, q) = (at(t0), at(t1));
            if run.is_empty() {
                run.push(if t0 == 0.0 {
                    seg_point(seg, a, &pts)
                } else {
                    untransform(p)
                });
            }
            if t1 == 1.0 {
                run.push(seg_point(seg, b, &pts));
            } else {
                run.push(untransform(q));
                out.push(std::mem::take(&mut run));
            }
        }
        if !run.is_empty() {
            out.push(run);
        }
    }
    out
}

/// The original point of `seg` whose transform is `p` (so that an unclipped
/// point keeps its exact value, not one through log and back).
fn seg_point(seg: &[(f64, f64)], p: (f64, f64), pts: &[(f64, f64)]) -> (f64, f64) {
    let i = pts
        .iter()
        .position(|q| *q == p)
        .expect("a point of the run");
    seg[i]
}

/// The range of the drawable values, padded a little (and made non-empty).
pub fn range(values: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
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

/// A limit on a logarithmic axis must be positive.
fn check_limits(lim: Option<(f64, f64)>, log: bool, flag: &str) -> Result<(), ViewError> {
    match lim {
        Some((lo, _)) if log && lo <= 0.0 => Err(ViewError::Usage(format!(
            "{flag} {lo},…: a logarithmic axis needs limits above 0"
        ))),
        _ => Ok(()),
    }
}

/// What a line plot draws: its runs per curve (clipped to the limits) and
/// its axis ranges.
#[derive(Debug)]
pub struct Lines {
    /// Per curve, its runs of points.
    pub segs: Vec<Vec<Vec<(f64, f64)>>>,
    /// The x axis's range.
    pub x: (f64, f64),
    /// The y axis's range.
    pub y: (f64, f64),
}

/// The runs of `curves` on `frame`'s axes, and the axes' ranges: the limits
/// given, else the data's (on the other axis, only the points within the
/// limits count).
pub fn lines(curves: &[Curve], frame: &Frame) -> Result<Lines, ViewError> {
    check_limits(frame.x_lim, frame.log_x, "--xlim")?;
    check_limits(frame.y_lim, frame.log_y, "--ylim")?;
    let segs: Vec<Vec<Vec<(f64, f64)>>> = curves.iter().map(|c| segments(c, frame)).collect();
    let within = |v: f64, lim: Option<(f64, f64)>| lim.is_none_or(|(lo, hi)| v >= lo && v <= hi);
    let pts = || segs.iter().flatten().flatten();
    let x = frame.x_lim.unwrap_or_else(|| {
        range(
            pts().filter(|p| within(p.1, frame.y_lim)).map(|p| p.0),
            frame.log_x,
        )
    });
    let y = frame.y_lim.unwrap_or_else(|| {
        range(
            pts().filter(|p| within(p.0, frame.x_lim)).map(|p| p.1),
            frame.log_y,
        )
    });
    let segs = if frame.x_lim.is_some() || frame.y_lim.is_some() {
        segs.iter()
            .map(|s| clip(s, x, y, (frame.log_x, frame.log_y)))
            .collect()
    } else {
        segs
    };
    Ok(Lines { segs, x, y })
}

/// A round step over `lo..hi`: the smallest of 1, 2 or 5 times a power of
/// ten that gives at most `max` steps.
fn tick_step(lo: f64, hi: f64, max: usize) -> f64 {
    let span = (hi - lo).abs();
    if span == 0.0 || !span.is_finite() {
        return 1.0;
    }
    let mut scale = 10f64.powf((span / max as f64).log10().floor());
    loop {
        for m in [1.0, 2.0, 5.0] {
            if span / (m * scale) <= max as f64 {
                return m * scale;
            }
        }
        scale *= 10.0;
    }
}

/// The decimals that show a multiple of `step` exactly (`0.25`: 2).
fn decimals(step: f64) -> usize {
    (0..=15)
        .find(|&d| {
            let s = step * 10f64.powi(d as i32);
            (s - s.round()).abs() < 1e-6 * s.abs().max(1.0)
        })
        .unwrap_or(15)
}

/// A tick label on a linear axis over `lo..hi` whose ticks are `step`
/// apart: fixed decimals as the step needs for magnitudes from 1e-3 to
/// 1e5, else scientific (`2.5e-5`); a value within float noise of 0 is `0`,
/// never `-0.0`.
pub fn tick_label(v: f64, lo: f64, hi: f64, step: f64) -> String {
    if v.abs() < step * 1e-6 {
        return "0".into();
    }
    let big = lo.abs().max(hi.abs());
    if (1e-3..1e5).contains(&big) {
        return format!("{v:.*}", decimals(step));
    }
    let e = big.log10().floor() as i32;
    let digits = decimals(step / 10f64.powi(e));
    let m = v / 10f64.powi(e);
    format!("{m:.digits$}e{e}")
}

/// A tick label on a logarithmic axis: up to three significant digits,
/// scientific outside 1e-3 to 1e5 (`1e-5`, `0.02`, `500`).
pub fn log_tick_label(v: f64) -> String {
    if v <= 0.0 || !v.is_finite() {
        return super::table::format_number(v);
    }
    let e = v.log10().floor() as i32;
    let m = v / 10f64.powi(e);
    let m = (m * 100.0).round() / 100.0;
    let mant = format!("{m:.2}")
        .trim_end_matches('0')
        .trim_end_matches('.')
        .to_owned();
    if (-3..5).contains(&e) {
        let v: f64 = format!("{mant}e{e}").parse().unwrap_or(v);
        format!("{v}")
    } else {
        format!("{mant}e{e}")
    }
}

/// The ticks of a colour bar over `lo..hi`: on a linear scale, multiples of
/// a round step (at most 6); on a logarithmic one, the powers of ten in the
/// range, with 2 and 5 times them when there are few.
pub fn bar_ticks(lo: f64, hi: f64, log: bool) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
        return if lo.is_finite() { vec![lo] } else { vec![] };
    }
    if log {
        let (e0, e1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
        let decades = e1 - e0;
        let mults: &[f64] = if decades <= 3 {
            &[1.0, 2.0, 5.0]
        } else if decades <= 5 {
            &[1.0, 3.0]
        } else {
            &[1.0]
        };
        let mut out = Vec::new();
        for e in e0..=e1 {
            for m in mults {
                let v: f64 = format!("{m}e{e}").parse().expect("a number");
                if v >= lo * (1.0 - 1e-12) && v <= hi * (1.0 + 1e-12) {
                    out.push(v);
                }
            }
        }
        out
    } else {
        let step = tick_step(lo, hi, 6);
        let first = (lo / step).ceil() as i64;
        let last = (hi / step).floor() as i64;
        (first..=last).map(|i| i as f64 * step).collect()
    }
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

/// viridis at t in [0, 1], from five of its stops, as (r, g, b).
pub fn viridis(t: f64) -> (u8, u8, u8) {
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
    (mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// The colour scale of a heat map: the range of its values (the positive
/// ones on a logarithmic scale) and where a value falls in it, 0 to 1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Scale {
    /// The smallest value coloured.
    pub lo: f64,
    /// The largest.
    pub hi: f64,
    /// Logarithmic.
    pub log: bool,
}

impl Scale {
    /// The scale of `values` (non-finite ones left out; on a logarithmic
    /// scale, those at or below 0 too).
    pub fn of(values: impl Iterator<Item = f64>, log: bool) -> Scale {
        let (lo, hi) = values
            .filter(|v| v.is_finite() && (!log || *v > 0.0))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            });
        Scale { lo, hi, log }
    }

    /// Whether `v` gets a colour.
    pub fn shows(&self, v: f64) -> bool {
        v.is_finite() && (!self.log || v > 0.0)
    }

    /// Where `v` falls, 0 at `lo` to 1 at `hi` (0.5 when they are equal).
    pub fn at(&self, v: f64) -> f64 {
        let (a, b, x) = (
            fwd(self.lo, self.log),
            fwd(self.hi, self.log),
            fwd(v, self.log),
        );
        if b > a { (x - a) / (b - a) } else { 0.5 }
    }
}

/// Each cell's colour (`None`: left blank): a category's palette colour,
/// or a number's viridis colour on `scale`.
pub fn cell_colours(heat: &Heat, scale: &Scale) -> Vec<Option<(u8, u8, u8)>> {
    heat.cells
        .iter()
        .map(|v| {
            let v = (*v)?;
            match &heat.categories {
                Some(_) => Some(PALETTE[(v as usize) % PALETTE.len()]),
                None if scale.shows(v) => Some(viridis(scale.at(v))),
                None => None,
            }
        })
        .collect()
}

/// The cell edges of sorted centres: halfway between neighbours, the outer
/// ones mirrored.
pub fn edges(c: &[f64]) -> Vec<f64> {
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

/// The figure formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// SVG, as plotters writes it.
    Svg,
    /// PNG, the SVG rasterised (anti-aliased).
    Png,
}

/// The extensions a figure's name may end in.
pub const EXTENSIONS: &str = ".svg or .png";

/// The format the extension of `path` names.
pub fn kind(path: &Path) -> Result<Kind, ViewError> {
    match path.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case("svg") => Ok(Kind::Svg),
        Some(e) if e.eq_ignore_ascii_case("png") => Ok(Kind::Png),
        _ => Err(ViewError::Usage(format!(
            "-o {}: a figure's name must end in {EXTENSIONS}",
            path.display()
        ))),
    }
}

/// The directory a file `path` goes into.
fn directory(path: &Path) -> PathBuf {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_owned(),
        _ => PathBuf::from("."),
    }
}

/// Why a file cannot be written into `path`'s directory, if it cannot: the
/// directory does not exist, is not a directory, or is not writable.
pub fn check_directory(path: &Path) -> Result<(), ViewError> {
    let dir = directory(path);
    let fail = |reason: String| {
        Err(ViewError::Write {
            path: path.to_owned(),
            reason,
        })
    };
    if !dir.exists() {
        return fail(format!("the directory {} does not exist", dir.display()));
    }
    if !dir.is_dir() {
        return fail(format!("{} is not a directory", dir.display()));
    }
    if !writable(&dir) {
        return fail(format!("the directory {} is not writable", dir.display()));
    }
    Ok(())
}

/// Whether this process may create files in `dir` (as root may in a
/// directory without write bits).
fn writable(dir: &Path) -> bool {
    use std::os::unix::ffi::OsStrExt;
    let Ok(c) = std::ffi::CString::new(dir.as_os_str().as_bytes()) else {
        return false;
    };
    // SAFETY: `c` is a NUL-terminated string that lives across the call;
    // access(2) only reads it.
    unsafe { libc::access(c.as_ptr(), libc::W_OK) == 0 }
}

/// Checks the figure's path before anything is drawn: its extension names a
/// format, and its directory exists and is writable. The errors name
/// `path` as given.
pub fn check_output(path: &Path) -> Result<Kind, ViewError> {
    let k = kind(path)?;
    check_directory(path)?;
    Ok(k)
}

/// The error of a failed write of `path`, in words.
pub fn write_error(path: &Path, e: &std::io::Error) -> ViewError {
    let dir = directory(path);
    let reason = match e.kind() {
        std::io::ErrorKind::NotFound => format!("the directory {} does not exist", dir.display()),
        std::io::ErrorKind::PermissionDenied => {
            format!("permission denied (the directory {})", dir.display())
        }
        std::io::ErrorKind::NotADirectory => format!("{} is not a directory", dir.display()),
        _ => e.to_string(),
    };
    ViewError::Write {
        path: path.to_owned(),
        reason,
    }
}

/// Draws `curves` into `path` (`.svg` or `.png`, by its extension).
pub fn line_plot(curves: &[Curve], frame: &Frame, path: &Path) -> Result<(), ViewError> {
    let lines = lines(curves, frame)?;
    let labels: Vec<&str> = curves.iter().map(|c| c.label.as_str()).collect();
    #[cfg(feature = "plot")]
    return super::draw::line_plot(&lines, &labels, frame, path);
    #[cfg(not(feature = "plot"))]
    {
        let _ = (lines, labels, path);
        Err(cannot_draw())
    }
}

/// Draws `heat` into `path`, with a colour bar (numbers) or a legend
/// (categories), the value's label beside it.
pub fn heat_map(
    heat: &Heat,
    value_label: &str,
    frame: &Frame,
    path: &Path,
) -> Result<(), ViewError> {
    #[cfg(feature = "plot")]
    return super::draw::heat_map(heat, value_label, frame, path);
    #[cfg(not(feature = "plot"))]
    {
        let _ = (heat, value_label, frame, path);
        Err(cannot_draw())
    }
}

/// The error of a build without the `plot` feature.
#[cfg(not(feature = "plot"))]
fn cannot_draw() -> ViewError {
    ViewError::Usage("this msd-sweep was built without its `plot` feature: it cannot draw".into())
}

/// A colour bar's number: four significant digits.
pub fn short(v: f64) -> String {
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

#[cfg(test)]
mod tests {
    use super::*;

    fn frame() -> Frame {
        Frame {
            width: 100,
            height: 100,
            ..Frame::default()
        }
    }

    #[test]
    fn gaps_split_curves_and_log_axes_drop_what_they_cannot_show() {
        let frame = Frame {
            log_y: true,
            ..frame()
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
        assert_eq!(viridis(0.0), (68, 1, 84));
        assert_eq!(viridis(1.0), (253, 231, 37));
        assert_eq!(viridis(0.5), (33, 145, 140));
        assert_eq!(edges(&[1.0, 2.0, 4.0]), vec![0.5, 1.5, 3.0, 5.0]);
        assert_eq!(short(174.442259083), "174.4");
        assert_eq!(short(6.42133656), "6.421");
        assert_eq!(short(0.0), "0");
        assert_eq!(short(1.5e-6), "1.500e-6");
    }

    /// A spike above the limit is cut where it crosses it, and the curve
    /// goes on where it comes back; points inside keep their exact values.
    #[test]
    fn limits_clip_lines_at_the_frame() {
        let seg = vec![vec![
            (0.0, 0.5),
            (1.0, 1.0),
            (2.0, 5.0),
            (3.0, 1.0),
            (4.0, 0.5),
        ]];
        let out = clip(&seg, (0.0, 4.0), (0.0, 2.0), (false, false));
        assert_eq!(
            out,
            vec![
                vec![(0.0, 0.5), (1.0, 1.0), (1.25, 2.0)],
                vec![(2.75, 2.0), (3.0, 1.0), (4.0, 0.5)]
            ]
        );
        // Wholly outside: nothing.
        assert!(
            clip(
                &[vec![(0.0, 3.0), (1.0, 4.0)]],
                (0.0, 1.0),
                (0.0, 2.0),
                (false, false)
            )
            .is_empty()
        );
        // On a log y axis the crossing is found in log space: 1 to 100
        // crosses 10 halfway.
        let out = clip(
            &[vec![(0.0, 1.0), (1.0, 100.0)]],
            (0.0, 1.0),
            (0.1, 10.0),
            (false, true),
        );
        assert_eq!(out.len(), 1);
        assert_eq!(out[0][0], (0.0, 1.0));
        assert!((out[0][1].0 - 0.5).abs() < 1e-12 && (out[0][1].1 - 10.0).abs() < 1e-9);
        // The limits are the axis ranges, and the other axis's range is
        // that of the points within them.
        let curve = Curve {
            label: "a".into(),
            y: "a".into(),
            by: None,
            points: vec![(0.0, 0.5), (1.0, 1.0), (2.0, 5.0), (3.0, 1.0), (10.0, 0.5)],
        };
        let f = Frame {
            y_lim: Some((0.0, 2.0)),
            ..frame()
        };
        let l = lines(&[curve], &f).unwrap();
        assert_eq!(l.y, (0.0, 2.0));
        assert_eq!(l.segs[0].len(), 2);
        let bad = Frame {
            log_y: true,
            y_lim: Some((0.0, 2.0)),
            ..frame()
        };
        assert!(
            lines(&[], &bad)
                .unwrap_err()
                .to_string()
                .contains("above 0")
        );
        assert_eq!(parse_limits("0,1.5"), Ok((0.0, 1.5)));
        assert_eq!(parse_limits(" -1e-3 , 2e-3"), Ok((-1e-3, 2e-3)));
        for bad in ["1,0", "1", "a,b", "0,inf", "1,1"] {
            assert!(parse_limits(bad).is_err(), "{bad}");
        }
    }

    /// Amplitudes near 1e-5 m read in scientific notation, never "0.0" or
    /// "-0.0"; ordinary ranges keep the decimals their step needs.
    #[test]
    fn tick_labels_show_small_values() {
        // plotters' ticks over -3e-5..3e-5 are 1e-5 apart.
        let f = |v: &f64| tick_label(*v, -3e-5, 3e-5, 1e-5);
        let labels: Vec<String> = [-3e-5, -1e-5, -1e-21, 0.0, 1e-5, 2e-5]
            .iter()
            .map(f)
            .collect();
        assert_eq!(labels, ["-3e-5", "-1e-5", "0", "0", "1e-5", "2e-5"]);
        let f = |v: &f64| tick_label(*v, 0.0, 2.5e-6, 5e-7);
        assert_eq!(f(&5e-7), "0.5e-6");
        assert_eq!(f(&1.5e-6), "1.5e-6");
        let f = |v: &f64| tick_label(*v, 0.0, 2.0, 0.2);
        assert_eq!(
            (f(&0.0), f(&0.2), f(&1.0)),
            ("0".into(), "0.2".into(), "1.0".into())
        );
        assert_eq!(tick_label(200.0, 0.0, 1000.0, 100.0), "200");
        assert_eq!(tick_label(0.30000000000000004, 0.0, 1.0, 0.1), "0.3");
        let f = |v: &f64| log_tick_label(*v);
        assert_eq!(
            (f(&1e-5), f(&0.02), f(&500.0), f(&1e3)),
            ("1e-5".into(), "0.02".into(), "500".into(), "1000".into())
        );
        assert_eq!(log_tick_label(2e6), "2e6");
        assert_eq!(
            bar_ticks(3.0, 174.0, true),
            vec![5.0, 10.0, 20.0, 50.0, 100.0]
        );
        assert_eq!(
            bar_ticks(0.5, 2e3, true),
            vec![1.0, 3.0, 10.0, 30.0, 100.0, 300.0, 1e3]
        );
        assert_eq!(
            bar_ticks(0.0, 1.0, false),
            vec![0.0, 0.2, 0.4, 0.6000000000000001, 0.8, 1.0]
        );
        let s = Scale::of([3.0, 30.0, 300.0, 0.0, f64::NAN].into_iter(), true);
        assert_eq!((s.lo, s.hi), (3.0, 300.0));
        assert!(!s.shows(0.0));
        assert!((s.at(30.0) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn figure_paths_are_checked_before_drawing() {
        let e = check_output(Path::new("x.jpg")).unwrap_err().to_string();
        assert_eq!(e, "-o x.jpg: a figure's name must end in .svg or .png");
        let e = check_output(Path::new("nodir-of-this-test/x.png"))
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "cannot write nodir-of-this-test/x.png: the directory nodir-of-this-test does not exist"
        );
        assert_eq!(check_output(Path::new("x.PNG")).unwrap(), Kind::Png);
    }
}
