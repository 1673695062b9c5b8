//! What an output path may be before anything is written to it: nothing yet,
//! or a regular file that is not the grid file.
//!
//! The commit protocol renames the new table over its target, and a rename
//! replaces whatever directory entry is there: a device such as `/dev/null`,
//! a FIFO, a socket, a symbolic link, or the grid file the sweep was read
//! from. So the target is checked first, and anything but a regular file is
//! refused. A symbolic link is refused too, whatever it points to: replacing
//! the link would leave the file it points to untouched (not what `-o link`
//! asks for), and writing through it would put the temporary file and the
//! rename in another directory, perhaps on another file system.

use std::fs::Metadata;
use std::os::unix::fs::{FileTypeExt, MetadataExt};
use std::path::{Path, PathBuf};

/// Why a path cannot be an output.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum TargetError {
    /// A directory, device, FIFO or socket: named by its kind.
    #[error("is a {0}, not a regular file")]
    NotRegular(&'static str),
    /// The grid file the sweep was read from (the same file, by device and
    /// inode: also through another name or a hard link).
    #[error("is the grid file {}", .0.display())]
    GridFile(PathBuf),
    /// A symbolic link, to the path it holds.
    #[error("is a symbolic link (to {}), not a regular file", .0.display())]
    Symlink(PathBuf),
}

/// Checks that `path` may be written by the commit protocol: it does not
/// exist, or it is a regular file that is not `grid_file`. Returns whether a
/// file is there (which only `--overwrite` may replace).
///
/// A path whose status cannot be read (other than "not found") is let
/// through: creating the temporary file beside it reports the real error.
pub fn check_target(path: &Path, grid_file: Option<&Path>) -> Result<bool, TargetError> {
    let meta = match std::fs::symlink_metadata(path) {
        Ok(meta) => meta,
        Err(_) => return Ok(false),
    };
    let kind = meta.file_type();
    if kind.is_symlink() {
        let to = std::fs::read_link(path).unwrap_or_default();
        return Err(TargetError::Symlink(to));
    }
    if !kind.is_file() {
        return Err(TargetError::NotRegular(kind_name(&meta)));
    }
    if let Some(grid) = grid_file
        // The grid file as it was read: through its symlinks.
        && let Ok(g) = std::fs::metadata(grid)
        && (g.dev(), g.ino()) == (meta.dev(), meta.ino())
    {
        return Err(TargetError::GridFile(grid.to_owned()));
    }
    Ok(true)
}

/// The kind of a file that is neither regular nor a symbolic link.
fn kind_name(meta: &Metadata) -> &'static str {
    let kind = meta.file_type();
    if kind.is_dir() {
        "directory"
    } else if kind.is_char_device() {
        "character device"
    } else if kind.is_block_device() {
        "block device"
    } else if kind.is_fifo() {
        "FIFO (named pipe)"
    } else if kind.is_socket() {
        "socket"
    } else {
        "special file"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn absent_and_regular_files_pass_and_say_whether_they_exist() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out.parquet");
        assert_eq!(check_target(&out, None), Ok(false));
        std::fs::write(&out, "old").unwrap();
        assert_eq!(check_target(&out, None), Ok(true));
        let grid = dir.path().join("g.toml");
        std::fs::write(&grid, "x").unwrap();
        assert_eq!(check_target(&out, Some(&grid)), Ok(true));
    }

    #[test]
    fn everything_else_is_refused_by_its_kind() {
        let dir = tempfile::tempdir().unwrap();
        assert_eq!(
            check_target(Path::new("/dev/null"), None),
            Err(TargetError::NotRegular("character device"))
        );
        assert_eq!(
            check_target(dir.path(), None),
            Err(TargetError::NotRegular("directory"))
        );
        let fifo = dir.path().join("fifo");
        let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
        // SAFETY: `c` is a NUL-terminated path that outlives the call.
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
        assert_eq!(
            check_target(&fifo, None),
            Err(TargetError::NotRegular("FIFO (named pipe)"))
        );
        let sock = dir.path().join("sock");
        let _listener = std::os::unix::net::UnixListener::bind(&sock).unwrap();
        assert_eq!(
            check_target(&sock, None),
            Err(TargetError::NotRegular("socket"))
        );
        let link = dir.path().join("link");
        std::os::unix::fs::symlink("elsewhere.parquet", &link).unwrap();
        assert_eq!(
            check_target(&link, None),
            Err(TargetError::Symlink("elsewhere.parquet".into()))
        );
    }

    #[test]
    fn the_grid_file_is_refused_under_any_of_its_names() {
        let dir = tempfile::tempdir().unwrap();
        let grid = dir.path().join("g.toml");
        std::fs::write(&grid, "x").unwrap();
        let hard = dir.path().join("hard.toml");
        std::fs::hard_link(&grid, &hard).unwrap();
        let refused = Err(TargetError::GridFile(grid.clone()));
        assert_eq!(check_target(&grid, Some(&grid)), refused);
        assert_eq!(check_target(&hard, Some(&grid)), refused);
        let dotted = dir.path().join(".").join("g.toml");
        assert_eq!(check_target(&dotted, Some(&grid)), refused);
        // The grid read through a symlink is the file the link points to.
        let via = dir.path().join("via.toml");
        std::os::unix::fs::symlink(&grid, &via).unwrap();
        assert_eq!(
            check_target(&grid, Some(&via)),
            Err(TargetError::GridFile(via.clone()))
        );
    }
}
