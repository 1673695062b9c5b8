//! The `msd-sweep` command. Everything it does is in the library's `cli`
//! module; this file only picks the allocator.

use std::process::ExitCode;

/// The program's allocator: mimalloc, whose arenas are backed by
/// transparent huge pages (2 MiB) where the kernel offers them.
///
/// A sweep streams its pages through buffers of a few hundred KiB, and the
/// process touches its peak memory once: with glibc's allocator and 4 KiB
/// pages that is a page fault per 4 KiB, and on virtual machines a fault
/// costs far more than its system time shows (each stalls the thread that
/// touches the page). With mimalloc a run takes a fortieth of the faults;
/// docs/performance.md gives the figures. Peak RSS rises (whole 2 MiB pages
/// are resident), still bounded by the pipeline. The library and its tests
/// and benches keep the system allocator.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// mimalloc's `mi_option_purge_delay` (its v3 `mi_option_t`, as built by
/// `libmimalloc-sys`, whose own constants do not list it).
const PURGE_DELAY: std::ffi::c_int = 15;

/// The option's default in that version, 1000 ms: what index
/// [`PURGE_DELAY`] reads before it is set, should the index still name that
/// option.
const PURGE_DELAY_DEFAULT: std::ffi::c_long = 1000;

unsafe extern "C" {
    fn mi_option_get(option: std::ffi::c_int) -> std::ffi::c_long;
    fn mi_option_set(option: std::ffi::c_int, value: std::ffi::c_long);
}

/// Tells mimalloc to keep the memory a run frees instead of returning it to
/// the kernel a second later, as `MIMALLOC_PURGE_DELAY=-1` does.
///
/// A sweep's page buffers are freed and allocated again at every row group:
/// returned, each came back as fresh pages that the kernel zeroes (a
/// 256 M-row run took 16 times the faults of a 16 M-row one). Kept, the faults
/// stop after the first row groups, and the peak RSS is unchanged (the
/// freed memory is what the next row group uses). A purge delay the user
/// set in the environment is left alone, and so is a mimalloc whose option
/// at that index does not read as the purge delay's default.
fn keep_freed_memory() {
    if std::env::var_os("MIMALLOC_PURGE_DELAY").is_some() {
        return;
    }
    // SAFETY: both are plain C functions of the linked mimalloc that take
    // an option index and a value; an index out of range is ignored (and
    // reads as 0).
    unsafe {
        if mi_option_get(PURGE_DELAY) == PURGE_DELAY_DEFAULT {
            mi_option_set(PURGE_DELAY, -1);
        }
    }
}

fn main() -> ExitCode {
    keep_freed_memory();
    msd_sweep::cli::main()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_purge_delay_is_the_option_set() {
        // The index names the purge delay: its default (the tests run
        // without MIMALLOC_PURGE_DELAY), then what was set.
        // SAFETY: as in `keep_freed_memory`.
        assert_eq!(unsafe { mi_option_get(PURGE_DELAY) }, PURGE_DELAY_DEFAULT);
        keep_freed_memory();
        // SAFETY: as above.
        assert_eq!(unsafe { mi_option_get(PURGE_DELAY) }, -1);
    }
}
