#!/usr/bin/env python3
"""Writes the seed recordings of fuzz_mcap_reader (committed beside this script): small MCAP files
written from the spec (https://mcap.dev/spec) independently of roachlab's writer, with
uncompressed chunks (Python's standard library has no zstd), message indexes, a summary with
statistics and chunk indexes, and the footer CRC. Run it again to regenerate them."""
import struct
import sys
import zlib
from pathlib import Path

MAGIC = b"\x89MCAP0\r\n"


def s(text):
    b = text.encode()
    return struct.pack("<I", len(b)) + b


def rec(op, body):
    return struct.pack("<BQ", op, len(body)) + body


def mcap(n_messages, per_chunk):
    schema = rec(0x03, struct.pack("<H", 1) + s("roach::ServiceStatus") + s("omgidl") + s("module roach { struct ServiceStatus { long x; }; };"))
    channel = rec(0x04, struct.pack("<HH", 1, 1) + s("roach/service_status") + s("cdr") + struct.pack("<I", 0))
    out = bytearray(MAGIC + rec(0x01, s("") + s("make_seeds.py")) + schema + channel)
    chunk_indexes = []
    for start in range(0, n_messages, per_chunk):
        records, index = b"", []
        times = []
        for i in range(start, min(n_messages, start + per_chunk)):
            t = 1_000_000_000 + 100_000_000 * i
            payload = b"\x00\x01\x00\x00" + struct.pack("<i", i)
            index.append((t, len(records)))
            records += rec(0x05, struct.pack("<HIQQ", 1, i, t, t) + payload)
            times.append(t)
        chunk = rec(0x06, struct.pack("<QQQI", times[0], times[-1], len(records), zlib.crc32(records)) + s("") + struct.pack("<Q", len(records)) + records)
        chunk_at = len(out)
        out += chunk
        mi_at = len(out)
        entries = b"".join(struct.pack("<QQ", t, o) for t, o in index)
        out += rec(0x07, struct.pack("<HI", 1, len(entries)) + entries)
        chunk_indexes.append(rec(0x08, struct.pack("<QQQQ", times[0], times[-1], chunk_at, len(chunk)) + struct.pack("<I", 10) + struct.pack("<HQ", 1, mi_at) + struct.pack("<Q", len(out) - mi_at) + s("") + struct.pack("<QQ", len(records), len(records))))
    out += rec(0x0F, struct.pack("<I", 0))
    summary_start = len(out)
    stats = rec(0x0B, struct.pack("<QHIIII", n_messages, 1, 1, 0, 0, len(chunk_indexes)) + struct.pack("<QQ", 1_000_000_000, 1_000_000_000 + 100_000_000 * (n_messages - 1)) + struct.pack("<I", 10) + struct.pack("<HQ", 1, n_messages))
    groups = [(0x03, schema), (0x04, channel), (0x0B, stats), (0x08, b"".join(chunk_indexes))]
    summary, offsets = b"", b""
    for op, body in groups:
        offsets += rec(0x0E, struct.pack("<BQQ", op, summary_start + len(summary), len(body)))
        summary += body
    offset_start = summary_start + len(summary)
    tail = summary + offsets
    footer = struct.pack("<BQQQ", 0x02, 20, summary_start, offset_start)
    crc = zlib.crc32(footer, zlib.crc32(tail))
    out += tail + footer + struct.pack("<I", crc) + MAGIC
    return bytes(out)


here = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).parent
(here / "three_chunks.mcap").write_bytes(mcap(9, 3))
(here / "one_message.mcap").write_bytes(mcap(1, 1))
whole = mcap(6, 2)
(here / "cut_in_chunk.mcap").write_bytes(whole[: len(whole) * 3 // 10])
