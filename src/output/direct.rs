//! The output file's writer: direct I/O where the file system allows it.
//!
//! A sweep writes hundreds of megabytes once and never reads them back. Through
//! the page cache, every byte is copied into the kernel, and the kernel's
//! writeback threads spend more CPU sending it to the disk: on two cores that
//! is CPU taken from the sweep. With `O_DIRECT` the device reads the bytes
//! straight from this writer's buffer, so the only copy is the one into the
//! buffer.
//!
//! Direct I/O needs the buffer, the file offset and the length aligned to the
//! device's block size; [`ALIGN`] (4 KiB) covers the usual 512-byte and 4 KiB
//! sectors. The writer collects bytes into an aligned buffer and writes whole
//! blocks; [`OutputFile::finish`] writes the last partial block padded with
//! zeros and cuts the file back to its true length.
//!
//! Where `O_DIRECT` is refused (at open, or by a write failing with
//! `EINVAL`), or buffered writes are asked for, the writer uses ordinary
//! buffered writes; the bytes written are the same either way.

use std::alloc::{Layout, alloc_zeroed, dealloc};
use std::fs::File;
use std::io::{self, Write};
use std::path::Path;
use std::ptr::NonNull;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, mpsc};
use std::thread::JoinHandle;

use super::copy_io_error;

/// Alignment of buffer addresses, file offsets and write lengths.
pub const ALIGN: usize = 4096;

/// Bytes collected before a write: large writes keep the device busy with few
/// system calls. 2 MiB writes the bench16m sweep as fast as 8 MiB did (one
/// hyperfine run, 1.07 s both), and a shard's short process touches a quarter
/// of the buffer memory (each first touch is a page fault, about 2.5 µs on the
/// CI machines).
const CAPACITY: usize = 2 << 20;

/// A zeroed, [`ALIGN`]-aligned heap buffer.
struct AlignedBuf {
    ptr: NonNull<u8>,
    len: usize,
}

// SAFETY: an `AlignedBuf` is the only owner of its allocation (no other
// pointer to it exists, and it is freed only by its own `Drop`), and the
// bytes are plain data with no thread affinity, so moving it to another
// thread moves sole ownership. Only the raw pointer keeps the compiler from
// deriving `Send`; `Sync` is not claimed.
unsafe impl Send for AlignedBuf {}

impl AlignedBuf {
    fn new(len: usize) -> Self {
        let layout = Self::layout(len);
        // SAFETY: the layout has a non-zero size.
        let ptr = NonNull::new(unsafe { alloc_zeroed(layout) })
            .unwrap_or_else(|| std::alloc::handle_alloc_error(layout));
        AlignedBuf { ptr, len }
    }

    fn layout(len: usize) -> Layout {
        Layout::from_size_align(len.max(ALIGN), ALIGN).expect("valid buffer layout")
    }

    fn as_slice(&self) -> &[u8] {
        // SAFETY: `ptr` owns `len` initialised (zeroed at allocation) bytes.
        unsafe { std::slice::from_raw_parts(self.ptr.as_ptr(), self.len) }
    }

    fn as_mut_slice(&mut self) -> &mut [u8] {
        // SAFETY: as in `as_slice`, and `&mut self` makes the access unique.
        unsafe { std::slice::from_raw_parts_mut(self.ptr.as_ptr(), self.len) }
    }
}

impl Drop for AlignedBuf {
    fn drop(&mut self) {
        // SAFETY: allocated in `new` with this layout.
        unsafe { dealloc(self.ptr.as_ptr(), Self::layout(self.len)) }
    }
}

/// A file written sequentially from the start, through aligned buffers, with
/// `O_DIRECT` when the file system accepts it.
///
/// Full buffers go to a writer thread, which writes them while the caller
/// fills the next one, so copying and waiting for the device overlap. At most
/// [`BUFFERS`] buffers exist; the caller waits when all are being written.
pub struct OutputFile {
    file: Arc<File>,
    direct: Arc<AtomicBool>,
    /// The buffer being filled.
    buf: AlignedBuf,
    /// Bytes of `buf` in use.
    filled: usize,
    /// Bytes handed to the writer thread (a multiple of [`ALIGN`] while
    /// direct, until the last block).
    offset: u64,
    /// Buffers neither being filled nor with the writer thread (all
    /// [`BUFFERS`] are allocated up front).
    spare: Vec<AlignedBuf>,
    /// The first write error, if any.
    failed: Option<io::Error>,
    /// Buffers with the writer thread.
    in_flight: usize,
    jobs: Option<mpsc::SyncSender<Job>>,
    returned: mpsc::Receiver<io::Result<AlignedBuf>>,
    thread: Option<JoinHandle<()>>,
}

/// Aligned buffers per file: one being filled, the others being written.
pub const BUFFERS: usize = 3;

/// A buffer to write: its first `len` bytes at `offset`.
struct Job {
    buf: AlignedBuf,
    len: usize,
    offset: u64,
}

impl OutputFile {
    /// Creates (or truncates) `path` for writing: with `try_direct`, direct
    /// where possible, else buffered.
    pub fn with_mode(path: &Path, try_direct: bool) -> io::Result<Self> {
        let direct = if try_direct { open_direct(path) } else { None };
        let (file, direct) = match direct {
            Some(file) => (file, true),
            None => (File::create(path)?, false),
        };
        let file = Arc::new(file);
        let direct = Arc::new(AtomicBool::new(direct));
        let (jobs, jobs_rx) = mpsc::sync_channel::<Job>(BUFFERS);
        let (returned_tx, returned) = mpsc::channel();
        let thread = {
            let (file, direct) = (file.clone(), direct.clone());
            std::thread::Builder::new()
                .name("msd-sweep-io".into())
                .spawn(move || {
                    for job in jobs_rx {
                        let bytes = &job.buf.as_slice()[..job.len];
                        let result = write_at(&file, &direct, bytes, job.offset).map(|()| job.buf);
                        if returned_tx.send(result).is_err() {
                            break;
                        }
                    }
                })?
        };
        Ok(OutputFile {
            file,
            direct,
            buf: AlignedBuf::new(CAPACITY),
            filled: 0,
            offset: 0,
            spare: (1..BUFFERS).map(|_| AlignedBuf::new(CAPACITY)).collect(),
            failed: None,
            in_flight: 0,
            jobs: Some(jobs),
            returned,
            thread: Some(thread),
        })
    }

    /// Whether writes bypass the page cache (they may stop doing so if the
    /// device refuses a direct write).
    pub fn is_direct(&self) -> bool {
        self.direct.load(Ordering::Relaxed)
    }

    /// Makes what was written so far durable, so that the fsync before the
    /// commit finds little left to do: buffered writes are written out and
    /// synced, so that dirty pages do not pile up; direct writes are waited
    /// for and synced too, because a direct write is only in the device's
    /// cache until a flush. On the CI machines' virtual disk the flush of a
    /// whole 366 MB file took 0.33 s at the end of the run; flushed after
    /// each row group while the workers compute the next, an eight-mass chain
    /// sweep went from 1.87 s to 1.47 s and bench16m from 1.32 s to 1.19 s
    /// (one hyperfine run, 8 runs each). The partly filled buffer is kept for
    /// later: a direct write is of whole blocks.
    pub fn write_back(&mut self) -> io::Result<()> {
        self.check()?;
        if !self.is_direct() {
            self.submit(self.filled)?;
        }
        self.wait_all()?;
        let synced = self.file.sync_data();
        synced.map_err(|e| self.fail(e))
    }

    /// Writes everything (a direct file's last partial block padded with
    /// zeros, then the file cut back to its length) and returns a handle to
    /// the file, not yet synced.
    pub fn finish(mut self) -> io::Result<File> {
        self.check()?;
        let (filled, end) = (self.filled, self.offset + self.filled as u64);
        let len = if self.is_direct() {
            filled.div_ceil(ALIGN) * ALIGN
        } else {
            filled
        };
        self.buf.as_mut_slice()[filled..len].fill(0);
        self.submit(len)?;
        self.wait_all()?;
        if len != filled {
            self.file.set_len(end)?;
        }
        // A second handle to the same open file; this one closes on drop.
        self.file.try_clone()
    }

    /// Hands the first `len` bytes of the buffer to the writer thread and
    /// takes another buffer: a spare one, else the next one written.
    fn submit(&mut self, len: usize) -> io::Result<()> {
        if len == 0 {
            return Ok(());
        }
        self.check()?;
        let next = match self.spare.pop() {
            Some(spare) => spare,
            // None is spare and `self.buf` is being filled: the others are
            // in flight.
            None => self.take_returned()?,
        };
        let buf = std::mem::replace(&mut self.buf, next);
        let job = Job {
            buf,
            len,
            offset: self.offset,
        };
        let sent = self.jobs.as_ref().expect("open until finish").send(job);
        if sent.is_err() {
            return Err(self.fail(io::Error::other("the file writer thread stopped")));
        }
        self.in_flight += 1;
        self.offset += len as u64;
        self.filled = 0;
        Ok(())
    }

    /// The next buffer back from the writer thread, or its write error
    /// (which every later call then returns too).
    fn take_returned(&mut self) -> io::Result<AlignedBuf> {
        debug_assert!(self.in_flight > 0, "waiting for a buffer none has");
        let returned = self
            .returned
            .recv()
            .unwrap_or_else(|_| Err(io::Error::other("the file writer thread stopped")));
        self.in_flight -= 1;
        returned.map_err(|e| self.fail(e))
    }

    /// Records `e` as the file's first error (kept if there already is one),
    /// and returns it.
    fn fail(&mut self, e: io::Error) -> io::Error {
        self.failed.get_or_insert_with(|| copy_io_error(&e));
        e
    }

    /// Waits until every submitted buffer is written; they become spares.
    fn wait_all(&mut self) -> io::Result<()> {
        while self.in_flight > 0 {
            let buf = self.take_returned()?;
            self.spare.push(buf);
        }
        Ok(())
    }

    /// The first write error, again, once one has happened: a file with a
    /// failed write is never finished.
    fn check(&self) -> io::Result<()> {
        match &self.failed {
            Some(e) => Err(copy_io_error(e)),
            None => Ok(()),
        }
    }
}

impl Drop for OutputFile {
    /// Closes the job channel and waits for the writer thread.
    fn drop(&mut self) {
        self.jobs = None;
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

impl Write for OutputFile {
    fn write(&mut self, data: &[u8]) -> io::Result<usize> {
        self.check()?;
        if self.filled == CAPACITY {
            self.submit(CAPACITY)?;
        }
        let n = data.len().min(CAPACITY - self.filled);
        self.buf.as_mut_slice()[self.filled..self.filled + n].copy_from_slice(&data[..n]);
        self.filled += n;
        Ok(n)
    }

    /// Nothing to do: full buffers are written as they fill, and
    /// [`OutputFile::write_back`] and [`OutputFile::finish`] write the rest.
    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

/// Writes `bytes` at `offset`; a direct write refused for its alignment
/// (`EINVAL`) turns direct I/O off for the file and is written again buffered.
fn write_at(file: &File, direct: &AtomicBool, bytes: &[u8], offset: u64) -> io::Result<()> {
    if !direct.load(Ordering::Relaxed) {
        return write_buffered_at(file, bytes, offset);
    }
    match write_all_at(file, bytes, offset) {
        Err(e) if direct.load(Ordering::Relaxed) && e.kind() == io::ErrorKind::InvalidInput => {
            direct.store(false, Ordering::Relaxed);
            clear_direct(file)?;
            write_buffered_at(file, bytes, offset)
        }
        r => r,
    }
}

/// Buffered writes in 1 MiB pieces.
fn write_buffered_at(file: &File, bytes: &[u8], offset: u64) -> io::Result<()> {
    for (i, piece) in bytes.chunks(1 << 20).enumerate() {
        write_all_at(file, piece, offset + (i << 20) as u64)?;
    }
    Ok(())
}

#[cfg(unix)]
fn write_all_at(file: &File, bytes: &[u8], offset: u64) -> io::Result<()> {
    std::os::unix::fs::FileExt::write_all_at(file, bytes, offset)
}

#[cfg(not(unix))]
fn write_all_at(mut file: &File, bytes: &[u8], offset: u64) -> io::Result<()> {
    use std::io::{Seek, SeekFrom};
    file.seek(SeekFrom::Start(offset))?;
    file.write_all(bytes)
}

#[cfg(target_os = "linux")]
fn open_direct(path: &Path) -> Option<File> {
    use std::os::unix::fs::OpenOptionsExt;
    std::fs::OpenOptions::new()
        .write(true)
        .create(true)
        .truncate(true)
        .custom_flags(libc::O_DIRECT)
        .open(path)
        .ok()
}

#[cfg(not(target_os = "linux"))]
fn open_direct(_path: &Path) -> Option<File> {
    None
}

#[cfg(target_os = "linux")]
fn clear_direct(file: &File) -> io::Result<()> {
    use std::os::fd::AsRawFd;
    let fd = file.as_raw_fd();
    // SAFETY: `F_GETFL` takes no argument and only reads the flags of `fd`,
    // which `file` keeps open for the whole call; no memory of ours is touched.
    let flags = unsafe { libc::fcntl(fd, libc::F_GETFL) };
    if flags < 0 {
        return Err(io::Error::last_os_error());
    }
    // SAFETY: `F_SETFL` takes an int (the flags) and only sets the status
    // flags of `fd`, still open; clearing `O_DIRECT` leaves it valid.
    if unsafe { libc::fcntl(fd, libc::F_SETFL, flags & !libc::O_DIRECT) } < 0 {
        return Err(io::Error::last_os_error());
    }
    Ok(())
}

#[cfg(not(target_os = "linux"))]
fn clear_direct(_file: &File) -> io::Result<()> {
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Writes `pieces` through an [`OutputFile`], flushing after every
    /// `flush_every` pieces, and returns what the file holds.
    fn round_trip(
        dir: &Path,
        try_direct: bool,
        pieces: &[Vec<u8>],
        flush_every: usize,
    ) -> (bool, Vec<u8>) {
        let path = dir.join("out.bin");
        let mut out = OutputFile::with_mode(&path, try_direct).unwrap();
        let direct = out.is_direct();
        for (i, p) in pieces.iter().enumerate() {
            out.write_all(p).unwrap();
            if (i + 1) % flush_every == 0 {
                out.write_back().unwrap();
            }
        }
        let file = out.finish().unwrap();
        file.sync_all().unwrap();
        (direct, std::fs::read(&path).unwrap())
    }

    #[test]
    fn bytes_arrive_in_order_whatever_the_sizes() {
        let dir = tempfile::tempdir().unwrap();
        // Sizes around the block and buffer sizes, with a seeded pattern so a
        // misplaced block shows.
        let sizes = [
            1,
            ALIGN - 1,
            ALIGN,
            ALIGN + 1,
            3 * ALIGN + 17,
            CAPACITY - 5,
            CAPACITY,
            CAPACITY + ALIGN + 3,
            2 * CAPACITY + 1,
            7,
        ];
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let pieces: Vec<Vec<u8>> = sizes
            .iter()
            .map(|&n| {
                (0..n)
                    .map(|_| {
                        state = state.wrapping_mul(6364136223846793005).wrapping_add(1);
                        (state >> 56) as u8
                    })
                    .collect()
            })
            .collect();
        let expected: Vec<u8> = pieces.concat();
        // Both modes, with a write-back after every piece (as the sink does
        // after every row group), every third piece, or never.
        for try_direct in [true, false] {
            for flush_every in [1, 3, usize::MAX] {
                let (direct, got) = round_trip(dir.path(), try_direct, &pieces, flush_every);
                let case = format!("direct {direct}, write-back every {flush_every}");
                assert!(try_direct || !direct, "{case}");
                assert_eq!(got.len(), expected.len(), "{case}");
                assert!(got == expected, "content differs, {case}");
            }
        }
    }

    #[test]
    fn empty_and_tiny_files_have_their_true_length() {
        let dir = tempfile::tempdir().unwrap();
        for try_direct in [true, false] {
            assert!(round_trip(dir.path(), try_direct, &[], 1).1.is_empty());
            let tiny = round_trip(dir.path(), try_direct, &[b"PAR1".to_vec()], 1).1;
            assert_eq!(tiny, b"PAR1");
        }
    }

    #[test]
    fn buffered_mode_survives_many_write_backs() {
        // More write-backs than buffers: each returns its buffers for reuse.
        let dir = tempfile::tempdir().unwrap();
        let pieces: Vec<Vec<u8>> = (0..4 * BUFFERS)
            .map(|i| vec![i as u8; 1000 + 4096 * (i % 3)])
            .collect();
        let (direct, got) = round_trip(dir.path(), false, &pieces, 1);
        assert!(!direct);
        assert!(got == pieces.concat());
    }

    #[test]
    fn a_write_error_is_returned_and_then_returned_again() {
        // /dev/full fails every write with ENOSPC (and refuses O_DIRECT).
        let full = Path::new("/dev/full");
        if !full.exists() {
            return;
        }
        let mut out = OutputFile::with_mode(full, true).unwrap();
        let piece = vec![7u8; CAPACITY];
        let mut errors = 0;
        // Enough writes to use every buffer several times over: each call
        // returns (no hang), and once the error is seen every later call
        // repeats it.
        for _ in 0..3 * BUFFERS {
            if let Err(e) = out.write_all(&piece) {
                assert_eq!(e.kind(), io::ErrorKind::StorageFull, "{e}");
                errors += 1;
            } else {
                assert_eq!(errors, 0, "a write succeeded after an error");
            }
        }
        assert!(errors > 0);
        let e = out.finish().expect_err("finish reports the failed write");
        assert_eq!(e.kind(), io::ErrorKind::StorageFull, "{e}");
    }
}
