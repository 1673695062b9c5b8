//! What the command prints and the small files it writes: stdout that a
//! closed pipe ends quietly, and files written whole or not at all.

use std::io::{ErrorKind, Write};
use std::path::Path;

use crate::error::exit;

/// Prints `text` on stdout. A reader that has gone (`| head`) ends the
/// output quietly instead of a panic: what it did not read it did not want.
pub(super) fn print(text: &str) {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => {}
        Err(e) if e.kind() == ErrorKind::BrokenPipe => {}
        Err(e) => eprintln!("msd-sweep: error: cannot write to stdout: {e}"),
    }
}

/// Prints `value` as pretty JSON and a newline, as [`print`] does.
pub(super) fn print_json(value: &impl serde::Serialize) {
    let mut text = serde_json::to_string_pretty(value).expect("reports serialize");
    text.push('\n');
    print(&text);
}

/// Makes `path` with `write` (which writes the temporary file it is given)
/// whole or not at all: a temporary file renamed into place, an existing
/// file replaced only with `overwrite`. Errors name `path`, never the
/// temporary file, and come with their exit code.
pub(super) fn write_new(
    path: &Path,
    overwrite: bool,
    write: impl FnOnce(&Path) -> Result<(), (i32, String)>,
) -> Result<(), (i32, String)> {
    use crate::output::commit::{WriteThroughError, write_through};
    write_through(path, overwrite, write).map_err(|e| match e {
        WriteThroughError::Io(e) => file_error(path, &e),
        WriteThroughError::Write(e) => e,
    })
}

/// An error creating or writing `path`, in the user's words, with its exit
/// code: 73 when it cannot be created, 74 when writing failed.
pub(super) fn file_error(path: &Path, e: &std::io::Error) -> (i32, String) {
    let shown = path.display();
    let parent = crate::output::commit::parent_dir(path);
    match e.kind() {
        ErrorKind::AlreadyExists => (
            exit::CANT_CREATE,
            format!("{shown} exists; give --overwrite to replace it"),
        ),
        ErrorKind::NotFound if !parent.is_dir() => (
            exit::CANT_CREATE,
            format!(
                "cannot create {shown}: the directory {} does not exist",
                parent.display()
            ),
        ),
        ErrorKind::PermissionDenied => (
            exit::CANT_CREATE,
            format!(
                "cannot create {shown}: permission denied (is {} writable?)",
                parent.display()
            ),
        ),
        _ => (
            exit::IO_ERR,
            format!("cannot write {shown}: {}", crate::output::plain_io(e)),
        ),
    }
}
