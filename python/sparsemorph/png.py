"""8-bit RGBA (and grey) PNGs in plain Python (zlib): the dataset tool's files and the goldens' pixels, with
no imaging package."""
import hashlib
import os
import pathlib
import struct
import zlib

import numpy as np


def write_png(path, image):
    """uint8 (H, W, 4) as an 8-bit RGBA PNG, or (H, W) as an 8-bit grey one (no filter, zlib level
    6): the same bytes for the same pixels on every machine. Written beside and renamed, so that no
    reader sees half a file."""
    image = np.ascontiguousarray(image, np.uint8)
    h, w = image.shape[:2]
    colour = 6 if image.ndim == 3 else 0
    raw = b"".join(b"\x00" + image[y].tobytes() for y in range(h))

    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)

    data = (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, colour, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b""))
    tmp = pathlib.Path(str(path) + f".{os.getpid()}.tmp")
    tmp.write_bytes(data)
    os.replace(tmp, path)
    return hashlib.sha256(data).hexdigest()


def read_png(path):
    """An 8-bit RGBA PNG's pixels as uint8 (H, W, 4), or a grey one's as (H, W), decoded here (no
    imaging package needed)."""
    data = pathlib.Path(path).read_bytes()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError(f"{path}: not a PNG file")
    i, idat = 8, b""
    while i < len(data):
        n, kind = struct.unpack(">I4s", data[i:i + 8])
        body = data[i + 8:i + 8 + n]
        if kind == b"IHDR":
            w, h, depth, colour = struct.unpack(">IIBB", body[:10])
            if depth != 8 or colour not in (0, 6):
                raise ValueError(f"{path}: not an 8-bit RGBA or grey PNG")
            n_ch = 4 if colour == 6 else 1
        elif kind == b"IDAT":
            idat += body
        i += 12 + n
    raw = np.frombuffer(zlib.decompress(idat), np.uint8).reshape(h, w * n_ch + 1)
    out = np.zeros((h, w * n_ch), np.int32)
    prev = np.zeros(w * n_ch, np.int32)
    for y in range(h):
        f, line = raw[y, 0], raw[y, 1:].astype(np.int32)
        if f == 0:
            row = line
        elif f == 2:
            row = (line + prev) & 255
        else:  # Sub, Average, Paeth depend on the pixel to the left: byte by byte
            row = np.zeros_like(line)
            for x in range(w * n_ch):
                a = row[x - n_ch] if x >= n_ch else 0
                b, c = prev[x], prev[x - n_ch] if x >= n_ch else 0
                if f == 1:
                    pred = a
                elif f == 3:
                    pred = (a + b) // 2
                else:
                    p = a + b - c
                    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                    pred = a if pa <= pb and pa <= pc else b if pb <= pc else c
                row[x] = (line[x] + pred) & 255
        out[y] = row
        prev = row
    return out.astype(np.uint8).reshape((h, w, 4) if n_ch == 4 else (h, w))
