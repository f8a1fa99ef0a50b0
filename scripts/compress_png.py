#!/usr/bin/env python3
"""Recompresses a PNG that rlshape wrote (stored deflate blocks, no zlib in the product) with
zlib at level 9, for pictures kept in the repository. The pixels are unchanged.

Usage: scripts/compress_png.py IN.png OUT.png
"""
import struct
import sys
import zlib


def chunk(kind, body):
    crc = zlib.crc32(kind + body) & 0xFFFFFFFF
    return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", crc)


def main(source, target):
    data = open(source, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        sys.exit(f"compress_png.py: {source} is not a PNG")
    pos, chunks, idat = 8, [], b""
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos:pos + 4])
        kind, body = data[pos + 4:pos + 8], data[pos + 8:pos + 8 + length]
        pos += 12 + length
        if kind == b"IDAT":
            idat += body
        else:
            chunks.append((kind, body))
    out = b"\x89PNG\r\n\x1a\n"
    for kind, body in chunks:
        if kind == b"IEND":
            out += chunk(b"IDAT", zlib.compress(zlib.decompress(idat), 9))
        out += chunk(kind, body)
    open(target, "wb").write(out)
    print(f"{target}: {len(data):,} B -> {len(out):,} B")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__.strip().splitlines()[-1])
    main(sys.argv[1], sys.argv[2])
