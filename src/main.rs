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

fn main() -> ExitCode {
    msd_sweep::cli::main()
}
