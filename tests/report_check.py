#!/usr/bin/env python3
"""Checks a page written by `hexclimb report` (used by tests/report*.test.sh).

  report_check.py page INDEX.html FEAS.csv [MAP_ID]
      The page is well-formed (every element closed, in order), self-contained
      (no network reference), its ids are unique, it holds exactly one
      svg#MAP_ID (default feasibility-map) whose cells equal, one for one, the rows of
      `hexclimb query --feasibility X Y --csv` (FEAS.csv): same (x, y), runs,
      successes, success rate and Wilson interval.
  report_check.py compare INDEX.html A.csv B.csv
      The comparison page's svg#difference-map has one cell per row, with
      data-diff = rate(B) - rate(A).
  report_check.py pixels INDEX.html SCREENSHOT.png
      The screenshot shows the feasibility map's cells in their own colours:
      inside each cell box (from the page's layout attributes) a pixel of the
      cell's fill colour, and more than one colour of the scale overall.
Exits non-zero with a message on the first failed check.
"""
import csv
import html.parser
import math
import re
import struct
import sys
import zlib

VOID = {"area", "base", "br", "col", "embed", "hr", "img", "input", "link", "meta", "source", "track", "wbr"}


def fail(msg):
    print("report_check: FAIL: " + msg, file=sys.stderr)
    sys.exit(1)


class Page(html.parser.HTMLParser):
    """Strict well-formedness: a stack of open elements; records every element."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.stack = []
        self.elements = []  # (tag, attrs dict, path of ancestor ids)
        self.errors = []

    def _open(self, tag, attrs, closes):
        a = dict(attrs)
        ids = [e[1].get("id") for e in self.stack if e[1].get("id")]
        self.elements.append((tag, a, ids))
        if not closes and tag not in VOID:
            self.stack.append((tag, a))

    def handle_starttag(self, tag, attrs):
        self._open(tag, attrs, False)

    def handle_startendtag(self, tag, attrs):
        self._open(tag, attrs, True)

    def handle_endtag(self, tag):
        if tag in VOID:
            return
        if not self.stack or self.stack[-1][0] != tag:
            top = self.stack[-1][0] if self.stack else "nothing"
            self.errors.append("</%s> closes <%s> at line %d" % (tag, top, self.getpos()[0]))
            return
        self.stack.pop()


def parse(path):
    with open(path, encoding="utf-8") as f:
        text = f.read()
    if not text.startswith("<!DOCTYPE html>"):
        fail(path + ": does not start with <!DOCTYPE html>")
    p = Page()
    p.feed(text)
    p.close()
    if p.errors:
        fail(path + ": not well-formed: " + "; ".join(p.errors[:5]))
    if p.stack:
        fail(path + ": unclosed elements at the end: " + ", ".join(t for t, _ in p.stack))
    # Self-contained: no script/style/image/font fetched from anywhere.
    for tag, a, _ in p.elements:
        for k in ("src", "href", "xlink:href"):
            v = a.get(k)
            if v is not None and not v.startswith("#"):
                fail("%s: <%s %s=%r> refers outside the page" % (path, tag, k, v))
        if tag == "link" or (tag == "script" and "src" in a):
            fail("%s: external <%s>" % (path, tag))
    for pattern in (r"url\((?!#)", r"@import", r"https?://(?!www\.w3\.org/2000/svg)"):
        m = re.search(pattern, text)
        if m:
            fail("%s: network reference %r near %r" % (path, m.group(0), text[m.start() - 40:m.end() + 40]))
    ids = [a["id"] for _, a, _ in p.elements if "id" in a]
    dup = {i for i in ids if ids.count(i) > 1}
    if dup:
        fail(path + ": duplicate ids " + ", ".join(sorted(dup)))
    return text, p.elements


def map_cells(elements, map_id, path):
    maps = [a for tag, a, _ in elements if a.get("id") == map_id]
    if len(maps) != 1:
        fail("%s: %d elements with id %s (expected exactly 1)" % (path, len(maps), map_id))
    if [tag for tag, a, _ in elements if a.get("id") == map_id] != ["svg"]:
        fail("%s: #%s is not an <svg>" % (path, map_id))
    cells = [a for tag, a, ids in elements
             if tag == "rect" and map_id in ids and "cell" in a.get("class", "").split()]
    return maps[0], cells


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def same_number(a, b):
    if a == "" or b == "":
        return a == b
    return float(a) == float(b)


def check_page(html_path, csv_path, map_id="feasibility-map"):
    _, elements = parse(html_path)
    svg, cells = map_cells(elements, map_id, html_path)
    header, rows = read_csv(csv_path)
    if header[2:] != ["runs", "successes", "success_rate", "ci95_lo", "ci95_hi"]:
        fail(csv_path + ": unexpected columns " + ",".join(header))
    if len(cells) != len(rows):
        fail("%s: %d cells in #%s, query --feasibility has %d rows" % (html_path, len(cells), map_id, len(rows)))
    nx, ny = int(svg["data-nx"]), int(svg["data-ny"])
    if nx * ny != len(rows):
        fail("%s: map is %d x %d but the table has %d cells" % (html_path, nx, ny, len(rows)))
    by_xy = {}
    for c in cells:
        by_xy[(c["data-x"], c["data-y"])] = c
    for r in rows:
        x, y, n, k, rate, lo, hi = r
        # query prints reals in shortest round-trip form; the page writes the same values.
        match = [c for (cx, cy), c in by_xy.items()
                 if (cx == x or (re.match(r"^-?[0-9.e+-]+$", x) and re.match(r"^-?[0-9.e+-]+$", cx)
                                 and float(cx) == float(x)))
                 and (cy == y or (re.match(r"^-?[0-9.e+-]+$", y) and re.match(r"^-?[0-9.e+-]+$", cy)
                                  and float(cy) == float(y)))]
        if len(match) != 1:
            fail("%s: %d cells for (%s, %s)" % (html_path, len(match), x, y))
        c = match[0]
        for name, want in (("data-n", n), ("data-k", k), ("data-rate", rate), ("data-ci-lo", lo), ("data-ci-hi", hi)):
            if not same_number(c.get(name, ""), want):
                fail("%s: cell (%s, %s): %s = %r, query --feasibility says %r" % (html_path, x, y, name,
                                                                                  c.get(name), want))
    print("report_check: %s: well-formed, self-contained, one #%s with %d x %d cells equal to %s"
          % (html_path, map_id, nx, ny, csv_path))


def check_compare(html_path, a_csv, b_csv):
    _, elements = parse(html_path)
    _, cells = map_cells(elements, "difference-map", html_path)
    _, ra = read_csv(a_csv)
    _, rb = read_csv(b_csv)
    if not (len(cells) == len(ra) == len(rb)):
        fail("%s: %d difference cells for %d / %d rows" % (html_path, len(cells), len(ra), len(rb)))
    for c, a, b in zip(cells, ra, rb):
        if (a[0], a[1]) != (b[0], b[1]):
            fail("the two tables differ in cells: %s vs %s" % (a[:2], b[:2]))
        if not (same_number(c["data-x"], a[0]) and same_number(c["data-y"], a[1])):
            fail("%s: cell (%s, %s) where the table has (%s, %s)" % (html_path, c["data-x"], c["data-y"], a[0], a[1]))
        want = "" if a[4] == "" or b[4] == "" else float(b[4]) - float(a[4])
        got = c.get("data-diff", "")
        if (want == "") != (got == "") or (want != "" and abs(float(got) - want) > 1e-12):
            fail("%s: cell (%s, %s): data-diff %r, expected %r" % (html_path, a[0], a[1], got, want))
    print("report_check: %s: difference map with %d cells = rate(B) - rate(A)" % (html_path, len(cells)))


def read_png(path):
    """Minimal PNG decoder: 8-bit greyscale/RGB/RGBA, non-interlaced.  Returns (w, h, rows of (r, g, b))."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        fail(path + ": not a PNG file")
    pos, idat, w = 8, b"", None
    while pos < len(data):
        length, ctype = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        pos += 12 + length
        if ctype == b"IHDR":
            w, h, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", body)
            if depth != 8 or colour not in (0, 2, 6) or interlace:
                fail("%s: unsupported PNG (depth %d, colour type %d, interlace %d)" % (path, depth, colour, interlace))
            bpp = {0: 1, 2: 3, 6: 4}[colour]
        elif ctype == b"IDAT":
            idat += body
        elif ctype == b"IEND":
            break
    if w is None:
        fail(path + ": no IHDR")
    raw = zlib.decompress(idat)
    stride = w * bpp
    rows, prev, i = [], bytearray(stride), 0
    for _ in range(h):
        ftype, line = raw[i], bytearray(raw[i + 1:i + 1 + stride])
        i += 1 + stride
        for x in range(stride):
            a = line[x - bpp] if x >= bpp else 0
            b = prev[x]
            c = prev[x - bpp] if x >= bpp else 0
            if ftype == 1:
                line[x] = (line[x] + a) & 255
            elif ftype == 2:
                line[x] = (line[x] + b) & 255
            elif ftype == 3:
                line[x] = (line[x] + (a + b) // 2) & 255
            elif ftype == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(line)
        prev = line
    if bpp == 1:
        return w, h, [[(r[x], r[x], r[x]) for x in range(w)] for r in rows]
    return w, h, [[(r[x * bpp], r[x * bpp + 1], r[x * bpp + 2]) for x in range(w)] for r in rows]


def hex_rgb(s):
    return tuple(int(s[i:i + 2], 16) for i in (1, 3, 5))


def check_pixels(html_path, png_path, tol=10):
    _, elements = parse(html_path)
    svg, cells = map_cells(elements, "feasibility-map", html_path)
    block = [a for _, a, _ in elements if a.get("id") == "map-block"][0]
    ox = float(block["data-page-left"]) + float(svg["data-grid-left"])
    oy = float(block["data-page-top"]) + float(svg["data-grid-top"])
    cw, ch, ny = float(svg["data-cell-w"]), float(svg["data-cell-h"]), int(svg["data-ny"])
    w, h, px = read_png(png_path)
    matched, colours, checked = 0, set(), 0
    for c in cells:
        if c.get("data-few") == "1" or c.get("data-n") == "0":
            continue  # hatched or blank by design
        checked += 1
        want = hex_rgb(c["data-fill"])
        x0 = ox + int(c["data-x-bin"]) * cw
        y0 = oy + (ny - 1 - int(c["data-y-bin"])) * ch
        hit = False
        for fx in (0.12, 0.3, 0.5, 0.7, 0.88):
            for fy in (0.12, 0.3, 0.5, 0.7, 0.88):
                X, Y = int(x0 + fx * cw), int(y0 + fy * ch)
                if 0 <= X < w and 0 <= Y < h and all(abs(p - q) <= tol for p, q in zip(px[Y][X], want)):
                    hit = True
        if hit:
            matched += 1
            colours.add(want)
    if checked == 0:
        fail(html_path + ": no cell to check (all hatched or empty)")
    if matched < max(1, math.ceil(0.9 * checked)):
        fail("%s: only %d of %d map cells show their colour in the screenshot" % (png_path, matched, checked))
    if len(colours) < 2:
        fail("%s: the map shows %d colour(s) of the scale (expected more than one)" % (png_path, len(colours)))
    # Not blank: the grid box is not one flat colour.
    box = {px[int(oy + j)][int(ox + i)] for i in range(0, int(cw * int(svg["data-nx"])), 3)
           for j in range(0, int(ch * ny), 3) if int(oy + j) < h and int(ox + i) < w}
    if len(box) < 3:
        fail("%s: the map box holds only %d distinct colours" % (png_path, len(box)))
    print("report_check: %s: %d of %d cells in their colour, %d distinct scale colours, %d colours in the box"
          % (png_path, matched, checked, len(colours), len(box)))


def main(argv):
    if len(argv) >= 3 and argv[0] == "page":
        check_page(*argv[1:4])
    elif len(argv) == 4 and argv[0] == "compare":
        check_compare(*argv[1:])
    elif len(argv) == 3 and argv[0] == "pixels":
        check_pixels(*argv[1:])
    else:
        fail("usage: see the docstring of tests/report_check.py")


if __name__ == "__main__":
    main(sys.argv[1:])
