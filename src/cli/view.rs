//! `msd-sweep plot` and `msd-sweep inspect`: a look at a result.

use std::path::PathBuf;

use clap::Args;

use super::{fail, out};
use crate::error::exit;
use crate::view::{self, table::ViewError};

/// The arguments of `inspect`.
#[derive(Args, Debug)]
pub(super) struct InspectArgs {
    /// The Parquet file or dataset directory.
    input: PathBuf,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

/// The arguments of `plot`.
#[cfg(feature = "plot")]
#[derive(Args, Debug)]
pub(super) struct PlotArgs {
    /// The Parquet file or dataset directory.
    input: PathBuf,
    /// The x column.
    #[arg(long, value_name = "COL")]
    x: String,
    /// A y column (repeat for several); with --heat, the heat map's y.
    #[arg(long = "y", value_name = "COL")]
    y: Vec<String>,
    /// One curve per value of this column, with a legend.
    #[arg(long, value_name = "COL")]
    by: Option<String>,
    /// Keep only these rows: "c=0.1,0.3,k=1" is c = 0.1 or 0.3, and k = 1
    /// (a bare value after a comma is one more value of the column before
    /// it; repeat --where to add more). A number matches the column's values
    /// within 1e-9, relative; one that matches none is refused, with the
    /// nearest. A category is given by its name.
    #[arg(long = "where", value_name = "COL=V,...")]
    where_: Vec<String>,
    /// A heat map of this column over (--x, --y).
    #[arg(long, value_name = "COL")]
    heat: Option<String>,
    /// Logarithmic x axis.
    #[arg(long = "log-x", alias = "logx")]
    log_x: bool,
    /// Logarithmic y axis.
    #[arg(long = "log-y", alias = "logy")]
    log_y: bool,
    /// Logarithmic colour scale of a heat map (values at or below 0 are
    /// left blank).
    #[arg(long = "log-z")]
    log_z: bool,
    /// The x axis's range, as LO,HI.
    #[arg(long, value_name = "LO,HI", allow_hyphen_values = true,
          value_parser = view::plot::parse_limits)]
    xlim: Option<(f64, f64)>,
    /// The y axis's range, as LO,HI (as 0,0.5): what lies beyond is cut at
    /// the frame.
    #[arg(long, value_name = "LO,HI", allow_hyphen_values = true,
          value_parser = view::plot::parse_limits)]
    ylim: Option<(f64, f64)>,
    /// The figure's title.
    #[arg(long)]
    title: Option<String>,
    /// The figure: .svg or .png.
    #[arg(short, long, value_name = "FIG")]
    output: PathBuf,
    /// Width x height in pixels.
    #[arg(long, default_value = "800x500", value_parser = size)]
    size: (u32, u32),
    /// Also write the points drawn as CSV (curve,x,y or x,y,value).
    #[arg(long, value_name = "CSV")]
    points: Option<PathBuf>,
    /// Replace an existing figure (or points file).
    #[arg(long)]
    overwrite: bool,
}

#[cfg(feature = "plot")]
fn size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("{s}: give WIDTHxHEIGHT in pixels, as 800x500"))?;
    let px = |v: &str| -> Result<u32, String> {
        match v.trim().parse::<u32>() {
            Ok(n) if (64..=8192).contains(&n) => Ok(n),
            _ => Err(format!("{s}: each side must be 64 to 8192 pixels")),
        }
    };
    Ok((px(w)?, px(h)?))
}

/// The exit code of a view's error.
pub(super) fn view_exit(e: &ViewError) -> i32 {
    match e {
        ViewError::UnknownColumn { .. } | ViewError::NoMatch { .. } | ViewError::Usage(_) => {
            exit::USAGE
        }
        ViewError::Data(_) | ViewError::Damaged { .. } => exit::DATA_ERR,
        ViewError::Open { .. } | ViewError::Read { .. } => exit::NO_INPUT,
        ViewError::Draw(_) => exit::IO_ERR,
        ViewError::Write { .. } => exit::CANT_CREATE,
    }
}

/// Describes a result; returns the exit code.
pub(super) fn inspect(args: InspectArgs) -> i32 {
    let report =
        match view::table::Table::open(&args.input).and_then(|t| view::inspect::inspect(&t)) {
            Ok(r) => r,
            Err(e) => return fail(view_exit(&e), &e),
        };
    if args.json {
        out::print_json(&report);
    } else {
        out::print(&report.text());
    }
    exit::OK
}

/// Draws a figure (and its points); returns the exit code.
#[cfg(feature = "plot")]
pub(super) fn plot(c: PlotArgs) -> i32 {
    for p in std::iter::once(&c.output).chain(&c.points) {
        if !c.overwrite && std::fs::symlink_metadata(p).is_ok() {
            let (code, msg) = out::file_error(p, &std::io::ErrorKind::AlreadyExists.into());
            return fail(code, msg);
        }
    }
    let conds = match c
        .where_
        .iter()
        .map(|w| view::table::parse_where(w))
        .collect::<Result<Vec<_>, _>>()
    {
        Ok(w) => w.concat(),
        Err(e) => return fail(view_exit(&e), &e),
    };
    let checked = view::plot::check_output(&c.output).and_then(|_| {
        c.points
            .as_deref()
            .map_or(Ok(()), view::plot::check_directory)
    });
    if let Err(e) = checked {
        return fail(view_exit(&e), &e);
    }
    let (ys, heat_y) = if c.heat.is_some() {
        if c.y.len() != 1 {
            return fail(exit::USAGE, "--heat COL needs --x COL and one --y COL");
        }
        (Vec::new(), c.y.first().cloned())
    } else {
        (c.y.clone(), None)
    };
    let req = view::PlotRequest {
        x: c.x.clone(),
        ys,
        by: c.by.clone(),
        heat: c.heat.clone(),
        heat_y,
        conds,
        frame: view::plot::Frame {
            title: c.title.clone(),
            x_label: String::new(),
            y_label: String::new(),
            log_x: c.log_x,
            log_y: c.log_y,
            log_z: c.log_z,
            x_lim: c.xlim,
            y_lim: c.ylim,
            width: c.size.0,
            height: c.size.1,
        },
    };
    let mut drawn = None;
    let result = out::write_new(&c.output, c.overwrite, |temp| {
        match view::plot(&c.input, &req, temp) {
            Ok(d) => {
                drawn = Some(d);
                Ok(())
            }
            Err(e) => Err((view_exit(&e), e.to_string())),
        }
    });
    if let Err((code, msg)) = result {
        return fail(code, msg);
    }
    let (drawn, resolved) = drawn.expect("drawn when written");
    if !resolved.is_empty() {
        eprintln!("msd-sweep: where {}", view::select::describe(&resolved));
    }
    if let Some(p) = &c.points {
        let csv = view::points_csv(&drawn);
        let written = out::write_new(p, c.overwrite, |temp| {
            std::fs::write(temp, &csv).map_err(|e| out::file_error(p, &e))
        });
        if let Err((code, msg)) = written {
            return fail(code, msg);
        }
    }
    eprintln!("msd-sweep: drew {}", c.output.display());
    exit::OK
}
