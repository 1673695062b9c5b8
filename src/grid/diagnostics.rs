//! Where an error points: byte spans of the grid text turned into lines,
//! columns and dotted keys; the errors of one file, gathered; and the
//! "did you mean" of a misspelt name.

use std::fmt;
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

    /// The text at `span`, as a message quotes it: its first line, cut to a
    /// few dozen characters.
    pub(super) fn snippet(&self, span: Range<usize>) -> String {
        let text = self.text.get(span).unwrap_or("");
        let line = text.lines().next().unwrap_or("");
        const MAX: usize = 40;
        if line.chars().count() > MAX || line.len() < text.trim_end().len() {
            let cut: String = line.chars().take(MAX).collect();
            format!("{}…", cut.trim_end())
        } else {
            line.to_owned()
        }
    }
}

/// The errors found so far in one grid file. Validation goes on past an
/// error wherever the next check does not depend on it, so that one run
/// reports every independent problem.
#[derive(Default)]
pub(super) struct Errors(Vec<GridError>);

impl Errors {
    pub(super) fn push(&mut self, e: GridError) {
        self.0.push(e);
    }

    /// The value of `r`, or `None` with its error kept.
    pub(super) fn keep<T>(&mut self, r: Result<T, GridError>) -> Option<T> {
        r.map_err(|e| self.push(e)).ok()
    }

    pub(super) fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    pub(super) fn into_vec(self) -> Vec<GridError> {
        self.0
    }
}

/// The one name of `known` close to `word`, if exactly one is closest: for
/// the "did you mean" of an unknown key. Close means that the case-blind
/// edit distance (with transpositions) is at most 2 and at most a third of
/// the longer name's length (at least 1): `M` → `m`, `horizn` → `horizon`,
/// `nm` → `num`, but not `x` → `m`, nor `mass` → `m`.
pub(super) fn closest<'a>(word: &str, known: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let w: Vec<char> = word.to_lowercase().chars().collect();
    let mut best: Option<(usize, &str)> = None;
    let mut tie = false;
    for name in known {
        let n: Vec<char> = name.to_lowercase().chars().collect();
        let d = edit_distance(&w, &n);
        let allowed = (w.len().max(n.len()) / 3).clamp(1, 2);
        if d > allowed {
            continue;
        }
        match best {
            Some((b, _)) if d > b => {}
            Some((b, _)) if d == b => tie = true,
            _ => {
                best = Some((d, name));
                tie = false;
            }
        }
    }
    best.filter(|_| !tie).map(|(_, name)| name)
}

/// `did you mean `x`? ` for a hint, or nothing.
pub(super) fn did_you_mean(guess: Option<&str>) -> String {
    guess.map_or_else(String::new, |g| format!("did you mean `{g}`? "))
}

/// Optimal-string-alignment distance: insertions, deletions, substitutions
/// and swaps of two neighbours each count 1.
fn edit_distance(a: &[char], b: &[char]) -> usize {
    let mut d = vec![vec![0usize; b.len() + 1]; a.len() + 1];
    for (i, row) in d.iter_mut().enumerate() {
        row[0] = i;
    }
    d[0] = (0..=b.len()).collect();
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            let mut v = (d[i - 1][j] + 1)
                .min(d[i][j - 1] + 1)
                .min(d[i - 1][j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                v = v.min(d[i - 2][j - 2] + 1);
            }
            d[i][j] = v;
        }
    }
    d[a.len()][b.len()]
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

/// At most this many errors of one grid file are shown; the rest are counted.
pub const MAX_SHOWN_ERRORS: usize = 20;

/// Every problem found in a grid file (at least one), in the order of the
/// file. A TOML syntax error comes alone: nothing else can be known.
///
/// Displayed one error after the other, each indented under the heading the
/// caller writes, at most [`MAX_SHOWN_ERRORS`] of them and then how many more
/// there are.
#[derive(Debug, Clone, PartialEq)]
pub struct GridErrors(Vec<GridError>);

impl std::error::Error for GridErrors {}

impl GridErrors {
    /// The errors, sorted by line and column.
    ///
    /// # Panics
    ///
    /// If `errors` is empty: a grid that failed has a reason.
    pub fn new(mut errors: Vec<GridError>) -> GridErrors {
        assert!(!errors.is_empty(), "an invalid grid has at least one error");
        errors.sort_by_key(|e| (e.line, e.column));
        GridErrors(errors)
    }

    /// The first error in the file.
    pub fn first(&self) -> &GridError {
        &self.0[0]
    }

    /// Every error, in file order.
    pub fn errors(&self) -> &[GridError] {
        &self.0
    }
}

impl From<GridError> for GridErrors {
    fn from(e: GridError) -> Self {
        GridErrors(vec![e])
    }
}

impl<'a> IntoIterator for &'a GridErrors {
    type Item = &'a GridError;
    type IntoIter = std::slice::Iter<'a, GridError>;
    fn into_iter(self) -> Self::IntoIter {
        self.0.iter()
    }
}

impl fmt::Display for GridErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, e) in self.0.iter().take(MAX_SHOWN_ERRORS).enumerate() {
            if i > 0 {
                f.write_str("\n")?;
            }
            for (j, line) in e.to_string().lines().enumerate() {
                if j > 0 {
                    f.write_str("\n")?;
                }
                write!(f, "  {line}")?;
            }
        }
        let more = self.0.len().saturating_sub(MAX_SHOWN_ERRORS);
        if more > 0 {
            let s = if more == 1 { "" } else { "s" };
            write!(f, "\n  … and {more} more error{s}, not shown")?;
        }
        Ok(())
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
    #[error("invalid grid file {}:\n{errors}", .path.display())]
    Invalid {
        /// The grid file.
        path: PathBuf,
        /// Where and what, every problem found.
        errors: GridErrors,
    },
}
