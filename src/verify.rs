//! `msd-sweep verify` of one file: reads every page and checks its CRC-32.
//!
//! Each column chunk named by the footer is read from the file and walked
//! page by page: every page header is decoded (the Thrift compact protocol,
//! [`page_header`]), the page's bytes after it are those its
//! `compressed_page_size` says, and where the header has a `crc` the CRC-32
//! of those bytes must equal it. A chunk must end exactly where its last
//! page does, and the offset index, where the file has one, must name the
//! data pages the walk found. The footer has no checksum: a change in it is
//! seen only where it breaks its structure or these sizes and offsets, and
//! the report says how many bytes are covered by checksums.
//!
//! Nothing is written, and nothing here knows of the pipeline, the grid or
//! datasets: a leaf, used by `inspect`, by `status` and by the dataset-wide
//! check of [`crate::shard::verify`].

use std::fs::File;
use std::path::{Path, PathBuf};

use parquet::file::metadata::{PageIndexPolicy, ParquetMetaData, ParquetMetaDataReader};
use serde::Serialize;

/// What one page header says of its page.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PageHeader {
    /// The page type (0 data, 2 dictionary, 3 data v2, ...).
    pub page_type: i32,
    /// Bytes of the page after its header, as stored.
    pub compressed_size: usize,
    /// The header's `crc`, if it has one.
    pub crc: Option<u32>,
    /// Bytes of the header itself.
    pub header_len: usize,
}

/// Compact-protocol types.
const T_TRUE: u8 = 1;
const T_FALSE: u8 = 2;
const T_BYTE: u8 = 3;
const T_I16: u8 = 4;
const T_I32: u8 = 5;
const T_I64: u8 = 6;
const T_DOUBLE: u8 = 7;
const T_BINARY: u8 = 8;
const T_LIST: u8 = 9;
const T_SET: u8 = 10;
const T_MAP: u8 = 11;
const T_STRUCT: u8 = 12;

/// Nesting deeper than this is not a page header.
const MAX_DEPTH: usize = 16;

/// A reader of Thrift compact-protocol bytes that fails, never panics, on
/// bytes that are not what it expects.
struct Compact<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl Compact<'_> {
    fn byte(&mut self) -> Result<u8, String> {
        let b = *self.bytes.get(self.at).ok_or("the header is cut off")?;
        self.at += 1;
        Ok(b)
    }

    fn varint(&mut self) -> Result<u64, String> {
        let mut value = 0u64;
        for shift in (0..64).step_by(7) {
            let b = self.byte()?;
            value |= u64::from(b & 0x7f) << shift;
            if b & 0x80 == 0 {
                return Ok(value);
            }
        }
        Err("a varint longer than 10 bytes".into())
    }

    fn zigzag(&mut self) -> Result<i64, String> {
        let v = self.varint()?;
        Ok((v >> 1) as i64 ^ -((v & 1) as i64))
    }

    fn i32(&mut self) -> Result<i32, String> {
        i32::try_from(self.zigzag()?).map_err(|_| "an i32 out of range".into())
    }

    fn skip_bytes(&mut self, n: u64) -> Result<(), String> {
        let end = (self.at as u64)
            .checked_add(n)
            .filter(|&e| e <= self.bytes.len() as u64)
            .ok_or("a field runs past the header")?;
        self.at = end as usize;
        Ok(())
    }

    /// Skips one value of type `t`.
    fn skip(&mut self, t: u8, depth: usize) -> Result<(), String> {
        if depth > MAX_DEPTH {
            return Err("nested too deep".into());
        }
        match t {
            T_TRUE | T_FALSE => Ok(()),
            T_BYTE => self.byte().map(drop),
            T_I16 | T_I32 | T_I64 => self.varint().map(drop),
            T_DOUBLE => self.skip_bytes(8),
            T_BINARY => {
                let n = self.varint()?;
                self.skip_bytes(n)
            }
            T_LIST | T_SET => {
                let h = self.byte()?;
                let n = match h >> 4 {
                    15 => self.varint()?,
                    n => u64::from(n),
                };
                self.fits(n)?;
                for _ in 0..n {
                    self.element(h & 0x0f, depth)?;
                }
                Ok(())
            }
            T_MAP => {
                let n = self.varint()?;
                if n > 0 {
                    self.fits(n)?;
                    let kv = self.byte()?;
                    for _ in 0..n {
                        self.element(kv >> 4, depth)?;
                        self.element(kv & 0x0f, depth)?;
                    }
                }
                Ok(())
            }
            T_STRUCT => {
                let mut id = 0i16;
                while let Some((field, t)) = self.field(&mut id)? {
                    let _ = field;
                    self.skip(t, depth + 1)?;
                }
                Ok(())
            }
            other => Err(format!("an unknown field type {other}")),
        }
    }

    /// One element of a list, set or map of type `t`: a boolean there is a
    /// byte of its own.
    fn element(&mut self, t: u8, depth: usize) -> Result<(), String> {
        if t == T_TRUE || t == T_FALSE {
            self.byte().map(drop)
        } else {
            self.skip(t, depth + 1)
        }
    }

    /// Refuses a count of `n` elements where fewer bytes are left (every
    /// element takes one at least).
    fn fits(&self, n: u64) -> Result<(), String> {
        if n > (self.bytes.len() - self.at) as u64 {
            return Err(format!("{n} elements in what is left of the header"));
        }
        Ok(())
    }

    /// The next field's id (Thrift's are i16) and type, or `None` at the
    /// struct's end.
    fn field(&mut self, id: &mut i16) -> Result<Option<(i16, u8)>, String> {
        let h = self.byte()?;
        if h == 0 {
            return Ok(None);
        }
        *id = match h >> 4 {
            0 => i16::try_from(self.zigzag()?).map_err(|_| "a field id out of range")?,
            delta => id
                .checked_add(i16::from(delta))
                .ok_or("a field id out of range")?,
        };
        Ok(Some((*id, h & 0x0f)))
    }
}

/// Decodes the page header at the start of `bytes`.
///
/// # Errors
///
/// A message when the bytes are not a page header with its three required
/// fields (cut off, an unknown type, a negative size).
pub fn page_header(bytes: &[u8]) -> Result<PageHeader, String> {
    let mut r = Compact { bytes, at: 0 };
    let (mut page_type, mut size, mut crc) = (None, None, None);
    let mut id = 0i16;
    while let Some((field, t)) = r.field(&mut id)? {
        match (field, t) {
            (1, T_I32) => page_type = Some(r.i32()?),
            (3, T_I32) => size = Some(r.i32()?),
            (4, T_I32) => crc = Some(r.i32()? as u32),
            (_, t) => r.skip(t, 0)?,
        }
    }
    let page_type = page_type.ok_or("a page header without its type")?;
    let size = size.ok_or("a page header without its size")?;
    let compressed_size = usize::try_from(size).map_err(|_| "a negative page size")?;
    Ok(PageHeader {
        page_type,
        compressed_size,
        crc,
        header_len: r.at,
    })
}

/// A damaged page, or a damaged column chunk.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Damage {
    /// The row group, 0-based.
    pub row_group: usize,
    /// The column's name (its path in the schema).
    pub column: String,
    /// The page within the column chunk, 0-based (the dictionary page
    /// first, where there is one); `None` when the chunk as a whole is wrong.
    pub page: Option<usize>,
    /// Where the page (or the chunk) starts in the file.
    pub offset: u64,
    /// What is wrong.
    pub what: String,
}

/// What `verify` found in one file.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct FileReport {
    /// The file.
    pub path: PathBuf,
    /// Its size in bytes.
    pub bytes: u64,
    /// Why the file cannot be read at all (its footer is damaged, or it is
    /// not Parquet), if so.
    pub unreadable: Option<String>,
    /// Pages read.
    pub pages: u64,
    /// Pages whose CRC-32 was checked.
    pub checked: u64,
    /// Bytes of pages whose CRC-32 was checked.
    pub checked_bytes: u64,
    /// Every damaged page or chunk.
    pub damage: Vec<Damage>,
}

impl FileReport {
    /// Whether nothing was found wrong (a file without checksums is intact
    /// as far as its structure shows: see [`FileReport::has_no_checksums`]).
    pub fn is_intact(&self) -> bool {
        self.unreadable.is_none() && self.damage.is_empty()
    }

    /// Whether the file has pages but none carries a checksum (another
    /// writer's file): intact as far as its structure shows, not verified.
    pub fn has_no_checksums(&self) -> bool {
        self.pages > 0 && self.checked == 0
    }

    /// What is wrong, without the file's name: why it is unreadable, or
    /// each damaged page or chunk; empty when intact.
    pub fn problems(&self) -> Vec<String> {
        if let Some(why) = &self.unreadable {
            return vec![format!("unreadable: {why}")];
        }
        self.damage
            .iter()
            .map(|d| {
                let page = d
                    .page
                    .map_or("its column chunk".into(), |p| format!("page {p}"));
                format!(
                    "row group {}, column {}, {page} (byte {}): {}",
                    d.row_group, d.column, d.offset, d.what
                )
            })
            .collect()
    }

    /// One line per finding: intact, unverifiable, unreadable, or each
    /// damaged page.
    pub fn lines(&self) -> Vec<String> {
        let path = self.path.display();
        let problems = self.problems();
        if !problems.is_empty() {
            let verdict = if self.unreadable.is_some() {
                ""
            } else {
                "damaged: "
            };
            return problems
                .iter()
                .map(|p| format!("{path}: {verdict}{p}"))
                .collect();
        }
        if self.has_no_checksums() {
            return vec![format!(
                "{path}: no checksums to verify: none of its {} pages carries a CRC-32 (another writer's file); its page structure is intact",
                self.pages
            )];
        }
        let unchecked = self.pages - self.checked;
        let mut line = format!(
            "{path}: intact: {} pages, {} of {} bytes under a CRC-32",
            self.checked, self.checked_bytes, self.bytes
        );
        if unchecked > 0 {
            line.push_str(&format!("; {unchecked} pages carry none"));
        }
        line.push_str(" (the rest, headers and footer, checked by structure only)");
        vec![line]
    }
}

/// Reads every page of the Parquet file at `path` and checks it (see the
/// module doc).
///
/// # Errors
///
/// When the file cannot be opened or read (an I/O error, not damage).
pub fn verify_file(path: &Path) -> std::io::Result<FileReport> {
    use std::os::unix::fs::FileExt;
    let file = File::open(path)?;
    let bytes = file.metadata()?.len();
    let mut report = FileReport {
        path: path.to_owned(),
        bytes,
        ..FileReport::default()
    };
    if bytes < 12 {
        report.unreadable = Some(format!("{bytes} bytes are too few for a Parquet file"));
        return Ok(report);
    }
    let mut magic = [0u8; 4];
    file.read_exact_at(&mut magic, 0)?;
    if &magic != b"PAR1" {
        report.unreadable = Some("it does not start with Parquet's magic bytes PAR1".into());
        return Ok(report);
    }
    let metadata = match footer(&file, PageIndexPolicy::Optional) {
        Ok(m) => m,
        Err(why) => match footer(&file, PageIndexPolicy::Skip) {
            // The footer decodes without its page index: the index is damaged.
            Ok(m) => {
                report.damage.push(Damage {
                    row_group: 0,
                    column: String::new(),
                    page: None,
                    offset: 0,
                    what: format!(
                        "the page index (column and offset indexes) does not decode: {why}"
                    ),
                });
                m
            }
            Err(why) => {
                report.unreadable = Some(why);
                return Ok(report);
            }
        },
    };
    let footer_start = bytes.saturating_sub(8 + footer_len(&file, bytes)?);
    // Chunks the footer places over one another are damage, and are not
    // read (a crafted footer could otherwise have every column read the
    // whole file).
    let mut ranges: Vec<(u64, u64, usize, usize)> = Vec::new();
    for (g, group) in metadata.row_groups().iter().enumerate() {
        for (c, column) in group.columns().iter().enumerate() {
            let start = chunk_start(column);
            if let (Ok(start), Ok(len)) = (
                u64::try_from(start),
                u64::try_from(column.compressed_size()),
            ) {
                ranges.push((start, start.saturating_add(len), g, c));
            }
        }
    }
    ranges.sort_unstable();
    let mut overlapping = std::collections::HashSet::new();
    for w in ranges.windows(2) {
        if w[1].0 < w[0].1 {
            overlapping.insert((w[0].2, w[0].3));
            overlapping.insert((w[1].2, w[1].3));
        }
    }
    let mut chunk = Vec::new();
    for (g, group) in metadata.row_groups().iter().enumerate() {
        for (c, column) in group.columns().iter().enumerate() {
            let name = column.column_path().string();
            let start = chunk_start(column);
            let len = column.compressed_size();
            let mut damaged = |page, offset, what: String| {
                report.damage.push(Damage {
                    row_group: g,
                    column: name.clone(),
                    page,
                    offset,
                    what,
                })
            };
            let (Ok(start), Ok(len)) = (u64::try_from(start), u64::try_from(len)) else {
                damaged(None, 0, "a negative offset or size in the footer".into());
                continue;
            };
            if overlapping.contains(&(g, c)) {
                damaged(
                    None,
                    start,
                    "the footer places it over another column chunk".into(),
                );
                continue;
            }
            if start < 4 || start.saturating_add(len) > footer_start {
                damaged(
                    None,
                    start,
                    format!(
                        "the footer places it at bytes {start}..{} of a file whose pages end at {footer_start}",
                        start.saturating_add(len)
                    ),
                );
                continue;
            }
            chunk.resize(len as usize, 0);
            file.read_exact_at(&mut chunk, start)?;
            let mut data_pages = Vec::new();
            let (mut at, mut page) = (0usize, 0usize);
            while at < chunk.len() {
                let offset = start + at as u64;
                let header = match page_header(&chunk[at..]) {
                    Ok(h) => h,
                    Err(why) => {
                        damaged(Some(page), offset, format!("the page header: {why}"));
                        break;
                    }
                };
                let body = at + header.header_len;
                let end = body.saturating_add(header.compressed_size);
                if end > chunk.len() {
                    damaged(
                        Some(page),
                        offset,
                        format!(
                            "the page runs {} bytes past its column chunk",
                            end - chunk.len()
                        ),
                    );
                    break;
                }
                report.pages += 1;
                if let Some(crc) = header.crc {
                    report.checked += 1;
                    report.checked_bytes += header.compressed_size as u64;
                    let actual = crc32fast::hash(&chunk[body..end]);
                    if actual != crc {
                        damaged(
                            Some(page),
                            offset,
                            format!("CRC-32 {actual:08x}, its header says {crc:08x}"),
                        );
                    }
                }
                if header.page_type != 2 {
                    data_pages.push((offset, (end - at) as u64));
                }
                at = end;
                page += 1;
            }
            if let Some(index) = metadata.page_index_for_row_group(g).offset_index(c) {
                let named: Vec<(u64, u64)> = index
                    .page_locations()
                    .iter()
                    .map(|p| (p.offset as u64, p.compressed_page_size as u64))
                    .collect();
                if at == chunk.len() && named != data_pages {
                    damaged(
                        None,
                        start,
                        "the offset index names other pages than the chunk holds".into(),
                    );
                }
            }
        }
    }
    Ok(report)
}

/// Where a column chunk starts: its dictionary page, if it has one (a zero
/// offset, which some writers set for none, is not one), else its first
/// data page.
fn chunk_start(column: &parquet::file::metadata::ColumnChunkMetaData) -> i64 {
    match column.dictionary_page_offset() {
        Some(d) if d > 0 => d.min(column.data_page_offset()),
        _ => column.data_page_offset(),
    }
}

/// The footer (and the page index, as `policy` says), or why it cannot be
/// read.
fn footer(file: &File, policy: PageIndexPolicy) -> Result<ParquetMetaData, String> {
    ParquetMetaDataReader::new()
        .with_page_index_policy(policy)
        .parse_and_finish(file)
        .map_err(|e| format!("its footer: {e}"))
}

/// The footer's length, from the 8 bytes at the end of the file.
fn footer_len(file: &File, bytes: u64) -> std::io::Result<u64> {
    use std::os::unix::fs::FileExt;
    let mut tail = [0u8; 8];
    file.read_exact_at(&mut tail, bytes - 8)?;
    Ok(u64::from(u32::from_le_bytes(
        tail[..4].try_into().expect("4 bytes"),
    )))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_header_reads_its_sizes_and_crc_and_skips_the_rest() {
        // type 0, uncompressed 100, compressed 60, crc -2, data page header
        // {num_values 7, encoding 0, 0, 0, statistics {max binary}}.
        let bytes = [
            0x15, 0x00, 0x15, 0xc8, 0x01, 0x15, 0x78, 0x15, 0x03, 0x1c, 0x15, 0x0e, 0x15, 0x00,
            0x15, 0x00, 0x15, 0x00, 0x1c, 0x18, 0x02, 0xaa, 0xbb, 0x00, 0x00, 0x00, 0xff,
        ];
        let h = page_header(&bytes).unwrap();
        assert_eq!(h.page_type, 0);
        assert_eq!(h.compressed_size, 60);
        assert_eq!(h.crc, Some(0xffff_fffe));
        assert_eq!(h.header_len, bytes.len() - 1);
        for cut in 0..bytes.len() - 1 {
            assert!(page_header(&bytes[..cut]).is_err(), "cut at {cut}");
        }
    }

    #[test]
    fn crafted_headers_are_errors_not_hangs_or_panics() {
        // A map of 2^63 booleans (field 1, type map), and a field id beyond
        // i16 followed by a delta.
        let map = [
            0x1b, 0x80, 0x80, 0x80, 0x80, 0x80, 0x80, 0x80, 0x80, 0x40, 0x11, 0x00,
        ];
        assert!(page_header(&map).is_err());
        let id = [
            0x05, 0xfe, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0x01, 0x00, 0x15, 0x00,
            0x00,
        ];
        assert!(page_header(&id).is_err());
        // Seeded random bytes: each is a header or an error, quickly.
        let mut state = 0x1234_5678_9abc_def0u64;
        for _ in 0..20_000 {
            let bytes: Vec<u8> = (0..40)
                .map(|_| {
                    state ^= state << 13;
                    state ^= state >> 7;
                    state ^= state << 17;
                    state as u8
                })
                .collect();
            if let Ok(h) = page_header(&bytes) {
                assert!(h.header_len <= bytes.len());
            }
        }
    }
}
