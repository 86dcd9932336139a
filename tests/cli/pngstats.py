# Content of a screenshot (headless Chromium's PNG of report.html): usage
#   pngstats.py IMAGE.png
# decodes the PNG (8-bit RGB or RGBA, stdlib only) and prints the fraction
# of pixels that are not near-white and the number of distinct colours
# (4 bits per channel): a blank or text-only page has few, embedded figures
# (colour maps, coloured curves) many.
import struct, sys, zlib

data = open(sys.argv[1], "rb").read()
assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
pos, idat = 8, b""
while pos < len(data):
    n, kind = struct.unpack(">I4s", data[pos:pos + 8])
    body = data[pos + 8:pos + 8 + n]
    if kind == b"IHDR":
        w, h, depth, ctype = struct.unpack(">IIBB", body[:10])
        assert depth == 8 and ctype in (2, 6), "want 8-bit RGB or RGBA"
    elif kind == b"IDAT":
        idat += body
    pos += 12 + n
bpp = 4 if ctype == 6 else 3
raw, stride, prev = zlib.decompress(idat), bpp * w, bytearray(bpp * w)
nonwhite, colours = 0, set()
for j in range(h):
    f = raw[j * (stride + 1)]
    line = bytearray(raw[j * (stride + 1) + 1:(j + 1) * (stride + 1)])
    for i in range(stride):
        a = line[i - bpp] if i >= bpp else 0
        b, c = prev[i], prev[i - bpp] if i >= bpp else 0
        if f == 1: line[i] = (line[i] + a) & 255
        elif f == 2: line[i] = (line[i] + b) & 255
        elif f == 3: line[i] = (line[i] + (a + b) // 2) & 255
        elif f == 4:
            p = a + b - c; pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
            line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
    prev = line
    for i in range(0, stride, 4 * bpp):  # every 4th pixel
        r, g, bl = line[i], line[i + 1], line[i + 2]
        nonwhite += min(r, g, bl) < 235
        colours.add((r >> 4, g >> 4, bl >> 4))
print("%.4f %d" % (nonwhite / (w * h / 4.0), len(colours)))
