//! The CRC-32 of every page this writer makes, in its page header.
//!
//! Parquet's `PageHeader` has an optional field 4, `crc`: the CRC-32 (the
//! zlib / ISO-HDLC polynomial, as `crc32fast` computes it) of the page's
//! bytes as stored, after the header: the compressed body. The parquet crate
//! (60.2.0) reads and, with its `crc` feature, checks it, but never writes it
//! (`CompressedPage::to_thrift_header` leaves it out, and the thrift types
//! are crate-private). The headers it serializes are therefore completed
//! here, in their Thrift compact encoding.

use std::io::Write;

use parquet::column::page::{CompressedPage, PageWriteSpec, PageWriter};
use parquet::file::writer::{SerializedPageWriter, TrackedWrite};

/// The compact protocol's type of an `i32` field.
const I32: u8 = 5;

/// Adds field 4 (`crc`) holding the CRC-32 of `body` to the serialized page
/// header `header`.
///
/// The header is as the parquet crate writes it: fields 1 to 3 (`type`,
/// `uncompressed_page_size`, `compressed_page_size`, each an `i32` with a
/// field delta of 1), then one of the page-type headers, fields 5 to 8, and
/// no `crc`. The new field goes between them, and the next field's delta
/// drops by one.
///
/// # Panics
///
/// When `header` is not of that form (a writer bug, never input data).
pub(crate) fn add_crc(header: &mut Vec<u8>, body: &[u8]) {
    let mut at = 0;
    for _ in 1..=3 {
        assert_eq!(header[at], 0x10 | I32, "page header fields 1 to 3");
        at += 1;
        while header[at] & 0x80 != 0 {
            at += 1;
        }
        at += 1;
    }
    let next = header[at];
    let delta = next >> 4;
    assert!(
        (2..=5).contains(&delta),
        "a page-type header (field 5 to 8) after field 3, and no crc"
    );
    let crc = crc32fast::hash(body) as i32;
    let mut field = vec![0x10 | I32];
    let mut zigzag = ((crc << 1) ^ (crc >> 31)) as u32;
    while zigzag >= 0x80 {
        field.push((zigzag as u8 & 0x7f) | 0x80);
        zigzag >>= 7;
    }
    field.push(zigzag as u8);
    field.push(((delta - 1) << 4) | (next & 0x0f));
    header.splice(at..=at, field);
}

/// Appends `page` to `out`, its header completed with the CRC-32 of its
/// body, and returns where and how large it is (as the parquet crate's
/// `SerializedPageWriter` would, with the longer header).
pub(crate) fn write_page(out: &mut TrackedWrite<Vec<u8>>, page: CompressedPage) -> PageWriteSpec {
    let body = page.data().to_vec();
    let mut scratch = TrackedWrite::new(Vec::with_capacity(64 + body.len()));
    let mut spec = SerializedPageWriter::new(&mut scratch)
        .write_page(page)
        .expect("writing to memory cannot fail");
    let mut header = scratch.into_inner().expect("memory flush cannot fail");
    header.truncate(header.len() - body.len());
    let before = header.len();
    add_crc(&mut header, &body);
    let added = header.len() - before;
    spec.offset = out.bytes_written() as u64;
    spec.bytes_written += added as u64;
    spec.compressed_size += added;
    spec.uncompressed_size += added;
    out.write_all(&header)
        .and_then(|()| out.write_all(&body))
        .expect("writing to memory cannot fail");
    spec
}

/// A page writer into memory whose pages carry their CRC-32: what a column
/// writer of the parquet crate (`get_column_writer`) is given, so that the
/// column chunk it makes is appended to a file with
/// `SerializedRowGroupWriter::append_column`.
#[derive(Clone, Default)]
pub(crate) struct MemoryPages {
    out: std::sync::Arc<std::sync::Mutex<Option<TrackedWrite<Vec<u8>>>>>,
}

impl MemoryPages {
    /// The bytes written so far, leaving the writer empty.
    pub(crate) fn take(&self) -> Vec<u8> {
        let mut out = self.out.lock().expect("not poisoned");
        out.take()
            .map(|w| w.into_inner().expect("memory flush cannot fail"))
            .unwrap_or_default()
    }
}

impl PageWriter for MemoryPages {
    fn write_page(&mut self, page: CompressedPage) -> parquet::errors::Result<PageWriteSpec> {
        let mut out = self.out.lock().expect("not poisoned");
        let out = out.get_or_insert_with(|| TrackedWrite::new(Vec::new()));
        Ok(write_page(out, page))
    }

    fn close(&mut self) -> parquet::errors::Result<()> {
        Ok(())
    }
}
