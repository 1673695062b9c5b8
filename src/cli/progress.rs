//! The progress line of a run on stderr, and counts in SI units.

use std::fmt;
use std::io::IsTerminal;
use std::time::Duration;

use indicatif::{ProgressBar, ProgressState, ProgressStyle};

use crate::shard::Shard;
use crate::{Grid, Phase};

/// The progress of a run on stderr when it is a terminal (hidden
/// otherwise): one line, `metrics` and then `trajectory`, each phase with its
/// own count, rate and time left.
pub(super) struct Progress {
    pub(super) bar: ProgressBar,
    phase: Phase,
    /// Rows of the trajectory table (0 without one).
    trajectory_rows: u64,
}

impl Progress {
    /// The progress line of a run of `grid` (of its `shard`).
    pub(super) fn new(grid: &Grid, shard: Option<Shard>) -> Progress {
        // A shard's rows, of both tables.
        let points = shard.map_or(grid.rows, |s| {
            let r = s.range(grid.rows);
            r.end - r.start
        });
        let bar = if std::io::stderr().is_terminal() {
            let bar = ProgressBar::new(points).with_style(style());
            bar.enable_steady_tick(Duration::from_millis(200));
            bar
        } else {
            ProgressBar::hidden()
        };
        bar.set_prefix(phase_name(Phase::Metrics));
        Progress {
            bar,
            phase: Phase::Metrics,
            trajectory_rows: grid
                .trajectory
                .as_ref()
                .map_or(0, |t| points * t.t.len() as u64),
        }
    }

    /// Shows `done` rows of `phase`; the first report of the trajectory
    /// phase restarts the line for the trajectory table's rows.
    pub(super) fn update(&mut self, phase: Phase, done: u64) {
        if phase != self.phase {
            self.phase = phase;
            self.bar.set_prefix(phase_name(phase));
            self.bar.set_length(self.trajectory_rows);
            self.bar.reset();
        }
        self.bar.set_position(done);
    }
}

fn phase_name(phase: Phase) -> &'static str {
    match phase {
        Phase::Metrics => "metrics",
        Phase::Trajectory => "trajectory",
    }
}

/// `trajectory ━━━━━━━━━━━━━━━━━━     5.2 M/16.0 M rows 22.2 M rows/s eta 1s`:
/// the bar takes what the terminal's width leaves (at most 52 columns are
/// text, so the line fits 60 columns), counts and rate in SI units.
fn style() -> ProgressStyle {
    ProgressStyle::with_template("{prefix:10} {wide_bar} {count} {rate} eta {eta}")
        .expect("valid template")
        .with_key("count", |s: &ProgressState, w: &mut dyn fmt::Write| {
            let len = s.len().unwrap_or(s.pos());
            let _ = write!(w, "{}/{} rows", si(s.pos() as f64), si(len as f64));
        })
        .with_key("rate", |s: &ProgressState, w: &mut dyn fmt::Write| {
            let _ = write!(w, "{}", rate(s.per_sec()));
        })
}

/// A count in SI units, three significant digits at most: `950`, `9.5 k`,
/// `22.2 M`, `123 M`.
fn si(x: f64) -> String {
    let (number, prefix) = si_parts(x);
    if prefix.is_empty() {
        number
    } else {
        format!("{number} {prefix}")
    }
}

/// A rate of rows per second: `950 rows/s`, `22.2 M rows/s`.
fn rate(per_sec: f64) -> String {
    format!("{} rows/s", si(per_sec))
}

/// A size in bytes with SI prefixes: `950 B`, `7.41 kB`, `138 MB`.
pub(super) fn bytes(n: u64) -> String {
    crate::columns::si_bytes(n)
}

/// `x` scaled to below 1000 with its SI prefix: whole below 1000 and from
/// 100 on, one decimal between (after rounding, so 999.96 is `1.0 k`).
/// Negative and non-finite values (a rate before any progress) count as 0.
fn si_parts(x: f64) -> (String, &'static str) {
    const PREFIXES: [&str; 7] = ["", "k", "M", "G", "T", "P", "E"];
    let mut v = if x.is_finite() { x.max(0.0) } else { 0.0 };
    for (i, prefix) in PREFIXES.iter().enumerate() {
        let number = if i == 0 || v >= 99.95 {
            format!("{v:.0}")
        } else {
            format!("{v:.1}")
        };
        if number.parse::<f64>().is_ok_and(|n| n < 1000.0) || i == PREFIXES.len() - 1 {
            return (number, prefix);
        }
        v /= 1000.0;
    }
    unreachable!("the last prefix returns")
}

#[cfg(test)]
mod tests {
    use std::io;
    use std::sync::{Arc, Mutex};

    use indicatif::{ProgressDrawTarget, TermLike};

    use super::*;

    #[test]
    fn rates_are_whole_or_three_digits_with_si_prefixes() {
        assert_eq!(rate(22_172_437.914_7), "22.2 M rows/s");
        assert_eq!(rate(950.4), "950 rows/s");
        assert_eq!(rate(999.6), "1.0 k rows/s");
        assert_eq!(rate(9_500.0), "9.5 k rows/s");
        assert_eq!(rate(123_456_789.0), "123 M rows/s");
        assert_eq!(rate(99_960.0), "100 k rows/s");
        assert_eq!(rate(1.5e9), "1.5 G rows/s");
        assert_eq!(rate(0.0), "0 rows/s");
        assert_eq!(rate(f64::NAN), "0 rows/s");
        assert_eq!(rate(f64::INFINITY), "0 rows/s");
        assert_eq!(si(3_707_600.0), "3.7 M");
        assert_eq!(bytes(7405), "7.41 kB");
        assert_eq!(bytes(478_525_307), "479 MB");
        assert_eq!(bytes(950), "950 B");
    }

    /// A terminal of a fixed width that keeps the lines drawn on it.
    #[derive(Debug, Clone)]
    struct Narrow {
        width: u16,
        lines: Arc<Mutex<Vec<String>>>,
    }

    impl TermLike for Narrow {
        fn width(&self) -> u16 {
            self.width
        }
        fn move_cursor_up(&self, _: usize) -> io::Result<()> {
            Ok(())
        }
        fn move_cursor_down(&self, _: usize) -> io::Result<()> {
            Ok(())
        }
        fn move_cursor_right(&self, _: usize) -> io::Result<()> {
            Ok(())
        }
        fn move_cursor_left(&self, _: usize) -> io::Result<()> {
            Ok(())
        }
        fn write_line(&self, s: &str) -> io::Result<()> {
            self.lines.lock().unwrap().push(s.to_owned());
            Ok(())
        }
        fn write_str(&self, s: &str) -> io::Result<()> {
            self.write_line(s)
        }
        fn clear_line(&self) -> io::Result<()> {
            Ok(())
        }
        fn flush(&self) -> io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn the_progress_line_fits_a_terminal_of_60_columns() {
        let term = Narrow {
            width: 60,
            lines: Arc::default(),
        };
        let bar = ProgressBar::with_draw_target(
            Some(16_000_000),
            ProgressDrawTarget::term_like(Box::new(term.clone())),
        )
        .with_style(style())
        .with_prefix("trajectory");
        bar.set_position(5_234_567);
        bar.tick();
        let lines = term.lines.lock().unwrap().clone();
        let line = lines.iter().rev().find(|l| !l.trim().is_empty()).unwrap();
        let width = line.chars().count();
        assert!(width <= 60, "{width} columns: {line:?}");
        // The bar takes the rest of the line: 60 columns, not a fixed 40.
        assert!(width >= 59, "{width} columns: {line:?}");
        assert!(line.starts_with("trajectory "), "{line:?}");
        assert!(line.contains(" 5.2 M/16.0 M rows "), "{line:?}");
        assert!(line.contains(" rows/s eta "), "{line:?}");
    }
}
