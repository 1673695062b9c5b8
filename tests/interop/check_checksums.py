"""Page checksums as pyarrow reads them.

Usage: python check_checksums.py MSD_SWEEP_BINARY SCRATCH_DIR

(1) Every sweep of sweeps/, both tables, read by pyarrow with
page_checksum_verification=True, equals the file read without it: the
checksums are the standard ones. (2) 200 seeded byte flips inside the data
pages of a zstd, a snappy and an uncompressed file: pyarrow with
verification raises on every one. The page bodies are found from the
footer and the page headers (Thrift compact protocol), decoded here.
"""
import pathlib, random, subprocess, sys

import pyarrow.parquet as pq

root = pathlib.Path(__file__).resolve().parents[2]
binary, scratch = sys.argv[1], pathlib.Path(sys.argv[2])


def varint(b, i):
    v = shift = 0
    while True:
        x = b[i]
        i += 1
        v |= (x & 0x7F) << shift
        shift += 7
        if not x & 0x80:
            return v, i


def skip(b, i, t):
    if t in (1, 2):
        return i
    if t == 3:
        return i + 1
    if t in (4, 5, 6):
        return varint(b, i)[1]
    if t == 7:
        return i + 8
    if t == 8:
        n, i = varint(b, i)
        return i + n
    if t in (9, 10):
        h = b[i]
        i += 1
        n = h >> 4
        if n == 15:
            n, i = varint(b, i)
        for _ in range(n):
            i = i + 1 if (h & 0x0F) in (1, 2) else skip(b, i, h & 0x0F)
        return i
    if t == 12:
        fid = 0
        while True:
            h = b[i]
            i += 1
            if h == 0:
                return i
            fid += h >> 4
            i = skip(b, i, h & 0x0F)
    raise ValueError(f"type {t}")


def header(b, i):
    """(compressed_page_size, page type, end of the header) at b[i:]."""
    fid, size, ptype = 0, None, None
    while True:
        h = b[i]
        i += 1
        if h == 0:
            return size, ptype, i
        fid += h >> 4
        t = h & 0x0F
        if fid in (1, 3) and t == 5:
            z, i = varint(b, i)
            value = (z >> 1) ^ -(z & 1)
            if fid == 1:
                ptype = value
            else:
                size = value
        else:
            i = skip(b, i, t)


def data_page_bodies(path):
    b = path.read_bytes()
    md = pq.ParquetFile(path).metadata
    bodies = []
    for g in range(md.num_row_groups):
        for c in range(md.num_columns):
            col = md.row_group(g).column(c)
            start = col.dictionary_page_offset if col.has_dictionary_page else col.data_page_offset
            end = start + col.total_compressed_size
            i = start
            while i < end:
                size, ptype, body = header(b, i)
                if ptype == 0:
                    bodies.append((col.path_in_schema, body, body + size))
                i = body + size
    return b, bodies


def run(grid, out, cwd=None):
    subprocess.run([binary, str(grid), "-o", str(out)], check=True, capture_output=True, cwd=cwd)


# (1) Every example, both tables: each in its own directory, as a grid may
# name its trajectory file.
files = 0
for grid in sorted((root / "sweeps").glob("*.toml")):
    here = scratch / grid.stem
    here.mkdir()
    run(grid, here / f"{grid.stem}.parquet", cwd=here)
    for f in sorted(here.glob("*.parquet")):
        checked = pq.read_table(f, page_checksum_verification=True)
        assert checked.equals(pq.read_table(f)), f
        files += 1
        f.unlink()
print(f"pyarrow verified every page of {files} files of sweeps/")

# (2) Seeded flips inside data pages.
rng = random.Random(20261224)
for codec in ["zstd", "snappy", "none"]:
    grid = scratch / f"{codec}.toml"
    grid.write_text(
        "[parameters]\nm = [1.0, 2.0]\nk = [1.0, 4.0, 9.0]\nc = [0.0, 0.3, 2.5]\n"
        "wf = { start = 0.0, stop = 3.0, num = 300 }\n"
        f'[output]\nrow_group_rows = 2000\ncompression = "{codec}"\n'
    )
    out = scratch / f"{codec}.parquet"
    run(grid, out)
    original, bodies = data_page_bodies(out)
    weights = [e - s for _, s, e in bodies]
    damaged = scratch / f"{codec}-damaged.parquet"
    for flip in range(200):
        column, start, end = rng.choices(bodies, weights)[0]
        at = rng.randrange(start, end)
        b = bytearray(original)
        b[at] ^= 1 << rng.randrange(8)
        damaged.write_bytes(b)
        try:
            pq.read_table(damaged, page_checksum_verification=True)
        except OSError as e:
            assert "CRC" in str(e) or "checksum" in str(e), e
        else:
            raise AssertionError(f"{codec}: flip at {at} in {column} not seen")
    print(f"{codec}: pyarrow raised on all 200 flips")
print("pyarrow checks every page")
