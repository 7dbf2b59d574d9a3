"""Writes the PNG fixtures of tests/grounding/png.cpp with Python's zlib (dynamic Huffman blocks),
every filter type, and the colour types the decoder reads. Pixel (x, y) of each image follows the
formulas in png.cpp. Run from this folder: python3 make_fixtures.py"""
import struct
import zlib


def chunk(kind, data):
    body = kind + data
    return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body) & 0xFFFFFFFF)


def paeth(a, b, c):
    p = a + b - c
    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
    return a if pa <= pb and pa <= pc else (b if pb <= pc else c)


def filtered(rows, bpp):
    out = b""
    prev = bytes(len(rows[0]))
    for y, row in enumerate(rows):
        f = y % 5
        line = bytearray()
        for i, v in enumerate(row):
            a = row[i - bpp] if i >= bpp else 0
            b = prev[i]
            c = prev[i - bpp] if i >= bpp else 0
            pred = [0, a, b, (a + b) // 2, paeth(a, b, c)][f]
            line.append((v - pred) & 0xFF)
        out += bytes([f]) + bytes(line)
        prev = row
    return out


def png(width, height, depth, colour, rows, bpp, extra=b""):
    ihdr = struct.pack(">IIBBBBB", width, height, depth, colour, 0, 0, 0)
    data = zlib.compress(filtered(rows, bpp), 9)
    # Split IDAT in two chunks to exercise concatenation.
    half = len(data) // 2
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + extra + chunk(b"tEXt", b"Comment\x00fixture") +
            chunk(b"IDAT", data[:half]) + chunk(b"IDAT", data[half:]) + chunk(b"IEND", b""))


W, H = 23, 17
rgb = [bytes(v for x in range(W) for v in ((x * 37 + y * 11) % 256, (x * 5 + y * 60) % 256, (x * y) % 256)) for y in range(H)]
open("rgb8.png", "wb").write(png(W, H, 8, 2, rgb, 3))
rgba = [bytes(v for x in range(W) for v in ((x * 37 + y * 11) % 256, (x * 5 + y * 60) % 256, (x * y) % 256, 200)) for y in range(H)]
open("rgba8.png", "wb").write(png(W, H, 8, 6, rgba, 4))
gray16 = [b"".join(struct.pack(">H", (x * 1000 + y * 97) % 65536) for x in range(W)) for y in range(H)]
open("gray16.png", "wb").write(png(W, H, 16, 0, gray16, 2))
palette = bytes(v for i in range(4) for v in (i * 60, 255 - i * 60, i * 20))
pal = [bytes((x + y) % 4 for x in range(W)) for y in range(H)]
open("palette8.png", "wb").write(png(W, H, 8, 3, pal, 1, chunk(b"PLTE", palette)))
