//! Where an error points: byte spans of the grid text turned into lines,
//! columns and dotted keys.

use std::ops::Range;

use std::path::PathBuf;

/// Where each error points: converts byte spans to lines and columns.
pub(super) struct Source<'a> {
    pub(super) text: &'a str,
}

impl Source<'_> {
    pub(super) fn error(
        &self,
        key: &str,
        span: Range<usize>,
        message: String,
        hint: &str,
    ) -> GridError {
        let (line, column) = line_col(self.text, span.start);
        GridError {
            key: key.to_owned(),
            line,
            column,
            message,
            hint: hint.to_owned(),
        }
    }
}

/// 1-based line and column (in characters) of byte offset `at` in `text`.
pub fn line_col(text: &str, at: usize) -> (usize, usize) {
    let at = at.min(text.len());
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[line_start..].chars().count() + 1)
}

/// The dotted key whose value contains byte offset `at`, as well as a line
/// scan can tell: the last `[table]` header above it and the key before the
/// `=` on its line. Used to name the key in errors the TOML parser reports
/// with a position only. Empty when no key is on that line.
pub fn key_at(text: &str, at: usize) -> String {
    let at = at.min(text.len());
    let line_start = text[..at].rfind('\n').map_or(0, |i| i + 1);
    let line = text[line_start..].lines().next().unwrap_or("");
    let table = text[..line_start].lines().rev().find_map(|l| {
        let l = l.trim();
        (l.starts_with('[') && !l.starts_with("[["))
            .then(|| l.trim_matches(['[', ']', ' ']).to_owned())
    });
    let key = line
        .split_once('=')
        .map(|(k, _)| k.trim().trim_matches('"').to_owned());
    match (table, key) {
        (_, None) => String::new(),
        (Some(t), Some(k)) if !k.is_empty() && !k.starts_with('[') => format!("{t}.{k}"),
        (None, Some(k)) if !k.is_empty() && !k.starts_with('[') => k,
        _ => String::new(),
    }
}

/// A problem in a grid file, located at a key.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}", self.render())]
pub struct GridError {
    /// Dotted key path, such as `parameters.m` (empty when the file does not parse).
    pub key: String,
    /// 1-based line of the offending value.
    pub line: usize,
    /// 1-based column of the offending value.
    pub column: usize,
    /// What is wrong, naming the value.
    pub message: String,
    /// How to fix it.
    pub hint: String,
}

impl GridError {
    fn render(&self) -> String {
        let at = format!("line {}, column {}", self.line, self.column);
        let mut s = if self.key.is_empty() {
            format!("{at}: {}", self.message)
        } else {
            format!("{at}: key `{}`: {}", self.key, self.message)
        };
        if !self.hint.is_empty() {
            s.push_str("\n  help: ");
            s.push_str(&self.hint);
        }
        s
    }
}

/// Why a grid file could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// The file does not exist or cannot be read.
    #[error("cannot read grid file {}: {source}", .path.display())]
    NotFound {
        /// The path given.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The file is not a valid grid.
    #[error("invalid grid file {}:\n  {error}", .path.display())]
    Invalid {
        /// The grid file.
        path: PathBuf,
        /// Where and what.
        error: Box<GridError>,
    },
}
