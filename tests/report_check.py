#!/usr/bin/env python3
"""Checks a page written by `hexclimb report` (used by tests/report*.test.sh).

  report_check.py page INDEX.html FEAS.csv [MAP_ID]
      The page is well-formed (every element closed, in order), self-contained
      (no network reference), its ids are unique, it holds exactly one
      svg#MAP_ID (default feasibility-map) whose cells equal, one for one, the rows of
      `hexclimb query --feasibility X Y --csv` (FEAS.csv): same (x, y), runs,
      successes, success rate and Wilson interval.
  report_check.py recount INDEX.html DB.sqlite
      The page's svg#feasibility-map, recounted here from the database's runs rows
      (this file's own binning of the sweep file, its own Wilson interval): per
      cell n, k, rate, and the interval within 1e-12.  (`page` compares the map
      with `query --feasibility`, which shares the report's code.)
  report_check.py compare INDEX.html A.csv B.csv
      The comparison page's svg#difference-map has one cell per row, with
      data-diff = rate(B) - rate(A).
  report_check.py pixels INDEX.html SCREENSHOT.png
      The screenshot shows the feasibility map's cells in their own colours:
      inside each cell box (from the page's layout attributes) a pixel of the
      cell's fill colour, and more than one colour of the scale overall; and
      the static bound's markers in the bound's colour where the page puts them.
  report_check.py bound INDEX.html DB.sqlite
      Every map of the page over a friction axis draws the static bound: per
      column (row) the largest runs.static_min_friction (NULL with a reason:
      infinite) of the runs there, recomputed here from the database with this
      file's own binning; each marker at the position its value has on the
      axis (recomputed), its circle at that pixel; the legend says it is a
      LOWER bound.
  report_check.py variants INDEX.html DB.sqlite
      (pole_ledge maps) Every cell of svg#feasibility-map names the variant most
      of its runs ran (recounted from runs.ledge_variant), and each variant's
      region is outlined along exactly its cells' boundary edges.
  report_check.py stages INDEX.html DB.sqlite
      The per-stage chart shows the stage_statics rows of its run, in order,
      with their binding constraint; its run is the one nearest the boundary.
  report_check.py views INDEX.html DB.sqlite LIMIT
      The views: each cell's row links the cell's earliest failure and first
      success (recomputed here), every linked run has a view file that exists
      or the replay --view command, at most LIMIT view files exist, and every
      map cell with runs links its row.
Exits non-zero with a message on the first failed check.
"""
import csv
import html.parser
import math
import os
import re
import sqlite3
import struct
import sys
import tomllib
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
    # Self-contained: no script/style/image/font fetched from anywhere; links only within the
    # page or to a view file of the report folder that exists.
    for tag, a, _ in p.elements:
        for k in ("src", "href", "xlink:href"):
            v = a.get(k)
            if v is None or v.startswith("#"):
                continue
            m = re.fullmatch(r"(views/[0-9a-f]{40}\.html)(#t=[0-9]+(\.[0-9]+)?)?", v) if tag == "a" and k == "href" else None
            if m:  # a view, or a view opened at a moment (#t=, the failure's time)
                if not os.path.isfile(os.path.join(os.path.dirname(path), m.group(1))):
                    fail("%s: link to %s, which does not exist" % (path, v))
                continue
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
    # The static bound: each marker's circle shows the bound's colour at its centre.
    bound = [(a, ids) for tag, a, ids in elements if tag == "path" and "bound-line" in a.get("class", "").split()
             and "feasibility-map" in ids]
    grid_right = float(svg["data-grid-left"]) + cw * int(svg["data-nx"])  # the legend's sample lies beyond
    marks = [a for tag, a, ids in elements if tag == "circle" and a.get("r") == "4" and "feasibility-map" in ids
             and float(a["cx"]) <= grid_right]
    if not bound or not marks:
        fail(html_path + ": the feasibility map draws no static bound to check")
    want = hex_rgb(bound[0][0]["stroke"])
    pl, pt = float(block["data-page-left"]), float(block["data-page-top"])
    shown = 0
    for c in marks:
        X, Y = int(pl + float(c["cx"])), int(pt + float(c["cy"]))
        near = [px[Y + dy][X + dx] for dx in (-1, 0, 1) for dy in (-1, 0, 1) if 0 <= Y + dy < h and 0 <= X + dx < w]
        if any(all(abs(p - q) <= tol for p, q in zip(v, want)) for v in near):
            shown += 1
    if shown < len(marks):
        fail("%s: only %d of %d static-bound markers show the bound's colour" % (png_path, shown, len(marks)))
    print("report_check: %s: %d of %d cells in their colour, %d distinct scale colours, %d colours in the box, "
          "%d static-bound markers drawn" % (png_path, matched, checked, len(colours), len(box), shown))


# ---------------------------------------------------------------- the database's runs, binned here

class Axis:
    """A varied key's binning, from the sweep file text (an independent copy of feasibility.hpp)."""

    def __init__(self, key, spec):
        self.key = key
        grid = spec.get("grid", {})
        ranges = spec.get("sample", {}).get("ranges", {})
        if key in grid:
            g = grid[key]
            if isinstance(g, dict):
                n = g["count"]
                g = [g["start"] + (g["stop"] - g["start"]) * k / (n - 1) for k in range(n)] if n > 1 else [g["start"]]
            self.exact, self.values, self.log = True, g, False
        elif key in ranges:
            r = ranges[key]
            self.exact, self.lo, self.hi, self.bins = False, r["lo"], r["hi"], r.get("bins", 1)
            self.log = r.get("scale") == "log"
        else:
            fail("key %s is not varied by the sweep" % key)

    def t(self, v):
        return math.log(v) if self.log else v

    def count(self):
        return len(self.values) if self.exact else self.bins

    def bin_of(self, v):
        if v is None:
            return -1
        if self.exact:
            for i, g in enumerate(self.values):
                if float(g) == float(v):
                    return i
            return -1
        if not (self.lo <= v <= self.hi):
            return -1
        f = (self.t(v) - self.t(self.lo)) / (self.t(self.hi) - self.t(self.lo))
        return min(max(int(math.floor(f * self.bins)), 0), self.bins - 1)

    def position(self, v):
        """Cell-centre coordinate of v, or 'below' / 'above' beyond the grid's edges."""
        if self.exact:
            c = [self.t(float(g)) for g in self.values]
            n = len(c)
            tv = self.t(v)
            if n == 1:
                pos = 0.0 if tv == c[0] else (-1.0 if tv < c[0] else 1.0)
            else:
                k = 0
                while k < n - 2 and (tv - c[k + 1]) * (c[1] - c[0]) > 0:
                    k += 1
                pos = k + (tv - c[k]) / (c[k + 1] - c[k])
        else:
            n = self.bins
            pos = (self.t(v) - self.t(self.lo)) / (self.t(self.hi) - self.t(self.lo)) * n - 0.5
        if pos < -0.5:
            return "below"
        if pos > n - 0.5:
            return "above"
        return pos


def sweep_of(db, path):
    row = db.execute("SELECT id, sweep_text FROM sweeps ORDER BY id DESC LIMIT 1").fetchone()
    if row is None:
        fail(path + ": no sweep")
    return row[0], tomllib.loads(row[1])


def column(key):
    return "p_" + re.sub(r"[^A-Za-z0-9]", "_", key)


def counted_runs(db, sweep, keys):
    cols = ", ".join('r."%s"' % column(k) for k in keys)
    q = ("SELECT r.key, r.status, r.success, r.failure_time_s, r.static_min_friction, r.static_reason, %s "
         "FROM runs r JOIN sweep_runs m ON m.key = r.key WHERE m.sweep = ? AND r.status IN ('done', 'error') "
         "ORDER BY m.run_index" % cols)
    return db.execute(q, (sweep,)).fetchall()


def run_bound(row):
    """The static bound of a run as the report reads it: a number, inf, or None (no bound)."""
    _, status, _, _, mu, reason = row[:6]
    if mu is not None:
        return mu
    if status == "done" and reason and not reason.startswith("no stances"):
        return math.inf
    return None


def svg_elements(elements, svg_id):
    return [(tag, a, ids) for tag, a, ids in elements if svg_id in ids]


def check_bound(html_path, db_path):
    text, elements = parse(html_path)
    db = sqlite3.connect("file:%s?mode=ro" % db_path, uri=True)
    sweep, spec = sweep_of(db, db_path)
    maps = [a for tag, a, _ in elements if tag == "svg" and "map" in a.get("class", "").split()]
    if not maps:
        fail(html_path + ": no map")
    checked = 0
    for m in maps:
        mid = m["id"]
        cells = [a for tag, a, ids in svg_elements(elements, mid) if tag == "rect" and "cell" in a.get("class", "").split()]
        # The map's axes: the two keys whose labels the cells carry, from the page's query hint.
        hint = re.search(r"--feasibility (\S+) (\S+) --sweep", text)
        xk, yk = hint.group(1), hint.group(2)
        if mid == "difference-map":
            continue
        if "friction" not in xk and "friction" not in yk:
            continue
        along_y = "friction" in yk
        fa, oa = (Axis(yk, spec), Axis(xk, spec)) if along_y else (Axis(xk, spec), Axis(yk, spec))
        rows = counted_runs(db, sweep, [xk, yk])
        want = {}
        for row in rows:
            bx = Axis(xk, spec).bin_of(row[6])
            by = Axis(yk, spec).bin_of(row[7])
            b = run_bound(row)
            if bx < 0 or by < 0 or b is None:
                continue
            k = bx if along_y else by
            want[k] = max(want.get(k, -math.inf), b)
        groups = [a for tag, a, ids in svg_elements(elements, mid) if tag == "g"
                  and "static-bound" in a.get("class", "").split()]
        if not want:
            if groups:
                fail("%s: #%s draws a static bound but no run has one" % (html_path, mid))
            continue
        if len(groups) != 1:
            fail("%s: #%s has friction on an axis but %d static-bound overlays (expected 1)" % (html_path, mid, len(groups)))
        if groups[0].get("data-axis") != ("y" if along_y else "x"):
            fail("%s: #%s: the bound is drawn along %s" % (html_path, mid, groups[0].get("data-axis")))
        marks = [(tag, a, ids) for tag, a, ids in svg_elements(elements, mid) if tag == "g"
                 and "bound-mark" in a.get("class", "").split()]
        got = {int(a["data-bin"]): a for _, a, _ in marks}
        if sorted(got) != sorted(want):
            fail("%s: #%s: bound marks at bins %s, runs with a bound in bins %s" % (html_path, mid, sorted(got), sorted(want)))
        top, ch = float(m["data-grid-top"]), float(m["data-cell-h"])
        left, cw = float(m["data-grid-left"]), float(m["data-cell-w"])
        ny = int(m["data-ny"])
        for k, w in want.items():
            a = got[k]
            b = math.inf if a["data-bound"] == "inf" else float(a["data-bound"])
            if b != w:
                fail("%s: #%s bin %d: static bound %r, the largest static_min_friction of its runs is %r"
                     % (html_path, mid, k, a["data-bound"], w))
            p = "infinite" if w == math.inf else fa.position(w)
            kind = a["data-kind"]
            if p in ("below", "above", "infinite"):
                if kind != p:
                    fail("%s: #%s bin %d: bound %r drawn as %s, expected %s" % (html_path, mid, k, w, kind, p))
                continue
            if kind != "inside" or abs(float(a["data-pos"]) - p) > 1e-9:
                fail("%s: #%s bin %d: bound %r at position %s (%s), expected %.6f"
                     % (html_path, mid, k, w, a.get("data-pos"), kind, p))
            circles = [ca for tag, ca, ids in elements if tag == "circle" and ids and ids[-1] == mid
                       and ca.get("r") == "4"]
            px = (top + (ny - 1 - p + 0.5) * ch) if along_y else (left + (p + 0.5) * cw)
            centre = (left + (k + 0.5) * cw) if along_y else (top + (ny - 1 - k + 0.5) * ch)
            hit = [c for c in circles if abs(float(c["cy" if along_y else "cx"]) - px) <= 0.011
                   and abs(float(c["cx" if along_y else "cy"]) - centre) <= 0.011]
            if not hit:
                fail("%s: #%s bin %d: no marker circle at the pixel of %r (%.2f)" % (html_path, mid, k, w, px))
        texts = "".join(t for t in re.findall(r'<g class="legend-entry" data-entry="bound">(.*?)</g>',
                                               svg_text(text, mid)))
        if "LOWER bound" not in texts:
            fail("%s: #%s: the static bound's legend entry does not say it is a LOWER bound" % (html_path, mid))
        checked += 1
    if checked == 0:
        fail(html_path + ": no map with a static bound to check")
    print("report_check: %s: static bound on %d map(s) equal to the runs' largest static_min_friction per column"
          % (html_path, checked))


def svg_text(text, svg_id):
    i = text.find('id="%s"' % svg_id)
    return text[i:text.find("</svg>", i)] if i >= 0 else ""


def check_stages(html_path, db_path):
    text, elements = parse(html_path)
    db = sqlite3.connect("file:%s?mode=ro" % db_path, uri=True)
    fig = [a for tag, a, _ in elements if a.get("id") == "stage-statics"]
    if len(fig) != 1:
        fail(html_path + ": no per-stage statics chart (#stage-statics)")
    key = fig[0]["data-key"]
    boundary = [a for _, a, _ in elements if a.get("id") == "boundary-run"]
    if not boundary:
        fail(html_path + ": no run nearest the boundary (#boundary-run)")
    if db.execute("SELECT count(*) FROM stage_statics WHERE key = ?", (boundary[0]["data-key"],)).fetchone()[0] \
            and key != boundary[0]["data-key"]:
        fail("%s: the per-stage chart shows run %s, not the run nearest the boundary %s"
             % (html_path, key, boundary[0]["data-key"]))
    rows = db.execute("SELECT stage_index, stage, min_friction, time_s, binding FROM stage_statics WHERE key = ? "
                      "ORDER BY stage_index", (key,)).fetchall()
    bars = [a for tag, a, ids in elements if tag == "g" and "bar" in a.get("class", "").split()
            and "stage-statics-chart" in ids]
    if len(bars) != len(rows) or not rows:
        fail("%s: %d stage bars for the %d stage_statics rows of %s" % (html_path, len(bars), len(rows), key))
    for b, (i, stage, mu, t, binding) in zip(bars, rows):
        want = ("inf" if t is not None else "") if mu is None else mu
        got = b["data-min-friction"]
        if int(b["data-stage-index"]) != i or b["data-stage"] != stage or b["data-binding"] != (binding or "") or \
                (got != want if isinstance(want, str) else float(got) != want):
            fail("%s: stage bar %s (%s, %s, %s) differs from stage_statics (%d, %s, %r, %s)"
                 % (html_path, b["data-stage-index"], b["data-stage"], got, b["data-binding"], i, stage, mu, binding))
    labels = re.findall(r'<text class="tick"[^>]*rotate\(-45\)">([^<]*)</text>|<text class="tick" text-anchor="middle"'
                        r'[^>]*>([^<]*)</text>', svg_text(text, "stage-statics-chart"))
    shown = [a or b for a, b in labels]
    for _, stage, _, _, _ in rows:
        if stage not in shown:
            fail("%s: stage %s is not named on the per-stage chart's axis" % (html_path, stage))
    print("report_check: %s: per-stage chart of %s equals its %d stage_statics rows" % (html_path, key[:12], len(rows)))


def check_views(html_path, db_path, limit):
    limit = int(limit)
    text, elements = parse(html_path)  # also: every view link's file exists
    db = sqlite3.connect("file:%s?mode=ro" % db_path, uri=True)
    sweep, spec = sweep_of(db, db_path)
    hint = re.search(r"--feasibility (\S+) (\S+) --sweep", text)
    xk, yk = hint.group(1), hint.group(2)
    ax, ay = Axis(xk, spec), Axis(yk, spec)
    cells = {}
    for row in counted_runs(db, sweep, [xk, yk]):
        bx, by = ax.bin_of(row[6]), ay.bin_of(row[7])
        if bx < 0 or by < 0:
            continue
        c = cells.setdefault((bx, by), {"failure": None, "success": None})
        if row[1] == "done" and row[2] == 1:
            c["success"] = c["success"] or row[0]
        else:
            t = row[3] if row[3] is not None else math.inf
            if c["failure"] is None or t < c["ft"]:
                c["failure"], c["ft"] = row[0], t
    trs = {a["id"]: a for tag, a, _ in elements if tag == "tr" and a.get("id", "").startswith("views-cell-")}
    for (bx, by), c in cells.items():
        tr = trs.get("views-cell-%d-%d" % (bx, by))
        if tr is None:
            fail("%s: no views row for cell (%d, %d)" % (html_path, bx, by))
        for what in ("failure", "success"):
            if tr.get("data-" + what) != c[what]:
                fail("%s: cell (%d, %d): linked %s %s, expected %s" % (html_path, bx, by, what, tr.get("data-" + what), c[what]))
    linked = {v for c in cells.values() for v in (c["failure"], c["success"]) if v}
    boundary = [a for _, a, _ in elements if a.get("id") == "boundary-run"]
    if boundary:
        linked.add(boundary[0]["data-key"])
    viewed = {a["data-key"] for tag, a, _ in elements if tag == "a" and "view-link" in a.get("class", "").split()}
    commands = {a["data-key"] for tag, a, _ in elements if tag == "code" and "view-command" in a.get("class", "").split()}
    for k in linked:
        if k not in viewed and k not in commands:
            fail("%s: run %s is linked but has neither a view nor a replay --view command" % (html_path, k))
    for m in re.findall(r'<code class="view-command" data-key="([0-9a-f]+)">([^<]*)</code>', text):
        if not m[1].startswith("hexclimb replay --db ") or ("--run %s --view " % m[0]) not in m[1]:
            fail("%s: bad replay command %r" % (html_path, m[1]))
    vdir = os.path.join(os.path.dirname(html_path), "views")
    files = sorted(f for f in os.listdir(vdir) if f != "three.js") if os.path.isdir(vdir) else []
    # The views share one three.js beside them (a report folder stays the unit to copy): each view page
    # loads it and inlines no copy of its own.
    if files:
        lib = os.path.join(vdir, "three.js")
        if not os.path.isfile(lib) or os.path.getsize(lib) < 100000:
            fail("%s: the views' shared views/three.js is missing or too small" % html_path)
        for f in files:
            page = open(os.path.join(vdir, f), encoding="utf-8").read()
            if '<script src="three.js" data-shared="1"></script>' not in page:
                fail("%s: views/%s does not load the shared three.js" % (html_path, f))
            if "REVISION" in page:
                fail("%s: views/%s inlines its own three.js" % (html_path, f))
    elif os.path.isdir(vdir) and os.path.isfile(os.path.join(vdir, "three.js")):
        fail("%s: views/three.js left without views" % html_path)
    if len(files) > limit:
        fail("%s: %d view files, more than the limit %d" % (html_path, len(files), limit))
    if sorted(k + ".html" for k in viewed) != files:
        fail("%s: the view links %s and the files in views/ %s differ" % (html_path, sorted(viewed), files))
    if len(viewed) != min(limit, len(linked)):
        fail("%s: %d views for %d linked runs and a limit of %d" % (html_path, len(viewed), len(linked), limit))
    note = [a for _, a, _ in elements if a.get("id") == "views-note"][0]
    if int(note["data-written"]) != len(viewed) or int(note["data-limit"]) != limit:
        fail("%s: the views note says %s written, limit %s" % (html_path, note["data-written"], note["data-limit"]))
    hrefs = {a["href"] for tag, a, ids in elements if tag == "a" and "feasibility-map" in ids}
    for (bx, by) in cells:
        if "#views-cell-%d-%d" % (bx, by) not in hrefs:
            fail("%s: map cell (%d, %d) does not link its views row" % (html_path, bx, by))
    print("report_check: %s: %d cells link their earliest failure and first success; %d views (limit %d), "
          "%d commands" % (html_path, len(cells), len(viewed), limit, len(commands - viewed)))


def wilson(k, n, z=1.959963984540054):
    """The Wilson score interval, written out here (analysis/feasibility.cpp has its own)."""
    if n == 0:
        return 0.0, 1.0
    p = k / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return (0.0 if k == 0 else max(0.0, centre - half)), (1.0 if k >= n else min(1.0, centre + half))


def open_map(html_path, db_path):
    """The page, the database, its sweep, and the map's axes as the page's query hint names them."""
    text, elements = parse(html_path)
    db = sqlite3.connect("file:%s?mode=ro" % db_path, uri=True)
    sweep, spec = sweep_of(db, db_path)
    hint = re.search(r"--feasibility (\S+) (\S+) --sweep", text)
    if not hint:
        fail(html_path + ": no query hint naming the map's axes")
    xk, yk = hint.group(1), hint.group(2)
    return text, elements, db, sweep, xk, yk, Axis(xk, spec), Axis(yk, spec)


def check_recount(html_path, db_path, map_id="feasibility-map"):
    text, elements, db, sweep, xk, yk, ax, ay = open_map(html_path, db_path)
    n, k = {}, {}
    for row in counted_runs(db, sweep, [xk, yk]):
        bx, by = ax.bin_of(row[6]), ay.bin_of(row[7])
        if bx < 0 or by < 0:
            continue
        n[(bx, by)] = n.get((bx, by), 0) + 1
        k[(bx, by)] = k.get((bx, by), 0) + (1 if row[2] == 1 else 0)
    svg, cells = map_cells(elements, map_id, html_path)
    nx, ny = int(svg["data-nx"]), int(svg["data-ny"])
    if (nx, ny) != (ax.count(), ay.count()) or len(cells) != nx * ny:
        fail("%s: #%s is %d x %d with %d cells; the sweep bins %s x %s into %d x %d"
             % (html_path, map_id, nx, ny, len(cells), xk, yk, ax.count(), ay.count()))
    seen = set()
    for c in cells:
        bx, by = int(c["data-x-bin"]), int(c["data-y-bin"])
        seen.add((bx, by))
        cn, ck = n.get((bx, by), 0), k.get((bx, by), 0)
        lo, hi = wilson(ck, cn)
        rate = ck / cn if cn else 0.0
        got = (int(c["data-n"]), int(c["data-k"]), float(c["data-rate"]), float(c["data-ci-lo"]), float(c["data-ci-hi"]))
        if got[0] != cn or got[1] != ck or abs(got[2] - rate) > 1e-12 or abs(got[3] - lo) > 1e-12 or abs(got[4] - hi) > 1e-12:
            fail("%s: cell (%d, %d) says n %d, k %d, rate %r, CI [%r, %r]; the runs give n %d, k %d, rate %r, CI [%r, %r]"
                 % ((html_path, bx, by) + got + (cn, ck, rate, lo, hi)))
    if len(seen) != nx * ny:
        fail("%s: #%s repeats a cell" % (html_path, map_id))
    print("report_check: %s: %d cells recounted from %d runs of %s: n, k, rate and Wilson interval agree"
          % (html_path, len(cells), sum(n.values()), db_path))


def check_variants(html_path, db_path, map_id="feasibility-map"):
    """Each cell of the map names the variant most of its runs ran (runs.ledge_variant, recounted here;
    a tie goes to the first name in order), and each variant's region is outlined: one g.region per
    variant whose path runs along exactly the cell edges between its cells and the others (or the
    map's border), in the page's own layout."""
    text, elements, db, sweep, xk, yk, ax, ay = open_map(html_path, db_path)
    cols = ", ".join('r."%s"' % column(k) for k in (xk, yk))
    rows = db.execute("SELECT r.ledge_variant, %s FROM runs r JOIN sweep_runs m ON m.key = r.key WHERE m.sweep = ? "
                      "AND r.status IN ('done', 'error')" % cols, (sweep,)).fetchall()
    counts = {}
    for v, x, y in rows:
        bx, by = ax.bin_of(x), ay.bin_of(y)
        if bx < 0 or by < 0 or v is None:
            continue
        counts.setdefault((bx, by), {}).setdefault(v, 0)
        counts[(bx, by)][v] += 1
    want = {c: sorted(vs.items(), key=lambda kv: (-kv[1], kv[0]))[0][0] for c, vs in counts.items()}
    if not want:
        fail(db_path + ": no run names a variant")
    svg, cells = map_cells(elements, map_id, html_path)
    nx, ny = int(svg["data-nx"]), int(svg["data-ny"])
    for c in cells:
        key = (int(c["data-x-bin"]), int(c["data-y-bin"]))
        if c.get("data-variant", "") != want.get(key, ""):
            fail("%s: cell %s names variant %r; its runs ran %r" % (html_path, key, c.get("data-variant"), want.get(key, "")))
    left, top = float(svg["data-grid-left"]), float(svg["data-grid-top"])
    cw, ch = float(svg["data-cell-w"]), float(svg["data-cell-h"])
    paths = {}
    name = ""
    for tag, a, ids in elements:
        if map_id not in ids:
            continue
        if tag == "g" and "region" in a.get("class", "").split():
            name = a.get("data-region", "")
        if tag == "path" and "region-line" in a.get("class", "").split():
            paths[name] = a.get("d", "")
    for v in sorted(set(want.values())):
        name = "no variant serves" if v == "none" else "variant " + v
        if name not in paths:
            fail("%s: no outline of %r (its cells: %d)" % (html_path, name, sum(1 for w in want.values() if w == v)))
        edges = set()
        for (i, j), w in want.items():
            if w != v:
                continue
            for di, dj, e in ((-1, 0, (i, j, i, j + 1)), (1, 0, (i + 1, j, i + 1, j + 1)), (0, -1, (i, j, i + 1, j)),
                              (0, 1, (i, j + 1, i + 1, j + 1))):
                if want.get((i + di, j + dj)) != v:
                    edges.add(e)
        got = set()
        for m in re.finditer(r"M([-0-9.]+) ([-0-9.]+)L([-0-9.]+) ([-0-9.]+)", paths[name]):
            x0, y0, x1, y1 = (float(g) for g in m.groups())
            e = (round((x0 - left) / cw), round(ny - (y0 - top) / ch), round((x1 - left) / cw), round(ny - (y1 - top) / ch))
            got.add(e)
        if got != edges:
            fail("%s: the outline of %r runs along %d cell edges, its cells' boundary has %d (%d differ)"
                 % (html_path, name, len(got), len(edges), len(got ^ edges)))
        del paths[name]
    if paths:
        fail("%s: outlines of variants no cell ran: %s" % (html_path, ", ".join(sorted(paths))))
    print("report_check: %s: %d cells name the variant their runs ran; %d variant regions outlined on their cells' edges"
          % (html_path, len(cells), len(set(want.values()))))


def main(argv):
    if len(argv) >= 3 and argv[0] == "page":
        check_page(*argv[1:4])
    elif len(argv) == 3 and argv[0] == "recount":
        check_recount(*argv[1:])
    elif len(argv) == 4 and argv[0] == "compare":
        check_compare(*argv[1:])
    elif len(argv) == 3 and argv[0] == "pixels":
        check_pixels(*argv[1:])
    elif len(argv) == 3 and argv[0] == "bound":
        check_bound(*argv[1:])
    elif len(argv) == 3 and argv[0] == "stages":
        check_stages(*argv[1:])
    elif len(argv) == 3 and argv[0] == "variants":
        check_variants(*argv[1:])
    elif len(argv) == 4 and argv[0] == "views":
        check_views(*argv[1:])
    else:
        fail("usage: see the docstring of tests/report_check.py")


if __name__ == "__main__":
    main(sys.argv[1:])
