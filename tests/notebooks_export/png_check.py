"""png_check.py FILE.png ...: each file must be a valid, non-blank PNG image.

Checks the signature, every chunk's CRC, the IHDR size (> 0), then decodes the pixels (zlib and
the five PNG row filters, 8-bit RGB or RGBA, not interlaced) and requires at least 16 distinct
colours with at least 1% of the pixels differing from the most common colour. `--self-test` first
shows that a blank image fails. Prints one line a file; exit status 1 on the first bad file.
"""
import struct
import sys
import zlib


def chunk(kind, body):
    return struct.pack('>I', len(body)) + kind + body + struct.pack('>I', zlib.crc32(kind + body))


def decode(data):
    """(width, height, {rgb bytes: pixel count})."""
    if data[:8] != b'\x89PNG\r\n\x1a\n':
        raise ValueError('no PNG signature')
    pos, idat, ihdr = 8, b'', None
    while pos < len(data):
        length, kind = struct.unpack('>I4s', data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        (crc,) = struct.unpack('>I', data[pos + 8 + length:pos + 12 + length])
        if zlib.crc32(kind + body) != crc:
            raise ValueError(f'bad CRC in chunk {kind!r}')
        if kind == b'IHDR':
            ihdr = struct.unpack('>IIBBBBB', body)
        elif kind == b'IDAT':
            idat += body
        elif kind == b'IEND':
            break
        pos += 12 + length
    if ihdr is None:
        raise ValueError('no IHDR chunk')
    width, height, depth, colour_type, _, _, interlace = ihdr
    if width <= 0 or height <= 0:
        raise ValueError(f'size {width}x{height}')
    if depth != 8 or colour_type not in (2, 6) or interlace != 0:
        raise ValueError(f'unsupported depth {depth}, colour type {colour_type}, interlace {interlace}')
    n = 3 if colour_type == 2 else 4
    raw = zlib.decompress(idat)
    stride = width * n
    if len(raw) != height * (stride + 1):
        raise ValueError('pixel data of the wrong length')
    prev, colours = bytes(stride), {}
    for y in range(height):
        start = y * (stride + 1)
        kind = raw[start]
        line = bytearray(raw[start + 1:start + 1 + stride])
        if kind == 1:
            for i in range(n, stride):
                line[i] = (line[i] + line[i - n]) & 255
        elif kind == 2:
            line = bytearray((a + b) & 255 for a, b in zip(line, prev))
        elif kind == 3:
            for i in range(stride):
                line[i] = (line[i] + ((line[i - n] if i >= n else 0) + prev[i]) // 2) & 255
        elif kind == 4:
            for i in range(stride):
                a = line[i - n] if i >= n else 0
                b = prev[i]
                c = prev[i - n] if i >= n else 0
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        elif kind != 0:
            raise ValueError(f'row {y}: filter {kind}')
        for x in range(0, stride, n):
            key = bytes(line[x:x + 3])
            colours[key] = colours.get(key, 0) + 1
        prev = bytes(line)
    return width, height, colours


def check(data):
    width, height, colours = decode(data)
    others = 1.0 - max(colours.values()) / (width * height)
    if len(colours) < 16 or others < 0.01:
        raise ValueError(f'blank: {len(colours)} colours, {others:.2%} of pixels off the main one')
    return f'{width}x{height}, {len(colours)} colours, {others:.1%} off the main colour'


def blank_png(width=64, height=32):
    rows = b''.join(b'\x00' + b'\xff' * (3 * width) for _ in range(height))
    return (b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', width, height, 8, 2, 0, 0, 0))
            + chunk(b'IDAT', zlib.compress(rows)) + chunk(b'IEND', b''))


def main(arguments):
    if arguments and arguments[0] == '--self-test':
        arguments = arguments[1:]
        try:
            check(blank_png())
        except ValueError as e:
            print(f'self-test: a blank image fails ({e})')
        else:
            print('self-test: a blank image passed the check', file=sys.stderr)
            return 1
    for path in arguments:
        try:
            print(f'{path}: {check(open(path, "rb").read())}')
        except (OSError, ValueError, zlib.error, struct.error) as e:
            print(f'{path}: not a valid image: {e}', file=sys.stderr)
            return 1
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
