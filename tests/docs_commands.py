#!/usr/bin/env python3
"""The documented commands, run: every command in a fenced block of README.md and docs/*.md.

  python3 tests/docs_commands.py HEXCLIMB [--list] [--page PAGE.md]...
      (from the source root; tests/docs.test.sh runs it on every page; --list prints the
      commands without running them, --page runs only those of the pages named)

A command is a line (with its `\\` continuations) of a ```sh / ```bash block, or of an
untagged block whose first line is one (the README's set-up block); `#` lines are
comments.  Each distinct command runs once, in the order of README.md then docs/*.md by
name, with `bash -c` in a scratch folder that looks like the source root (configs/,
scripts/, tests/ linked, build/hexclimb and `hexclimb` on PATH = HEXCLIMB, results/
empty).  The test fails when a command exits non-zero (an unknown subcommand or flag
exits 2), when a command has no rule here (a new kind of command: run it or skip it
below, with the reason), when a relative link of a page does not resolve, or when the
README no longer starts with `make demo` and `make test`.

What a command needs that the docs leave to the reader comes from fixtures made first:
  results/x.sqlite, x.sqlite, A.sqlite, B.sqlite   a tiny walk sweep (friction x step
      length, 8 runs of a 0.3 m walk with a hold stage) as sweeps "old" and "new"
  results/walk_friction.sqlite    the same
  results/demo.sqlite + results/demo/report   the demo sweep, a tenth of its runs (--shard 8/10), and its report
  SWEEP.toml                      the tiny sweep's file
and these substitutions (documented placeholders and optional parts):
  --run 3f2a9c        the key of a successful run of the command's --db (one of a sweep's own runs)
  NAME-OR-ID, NAME_OR_ID   the latest fixture sweep, "new"
  /tmp/               the scratch folder's tmp/
  [--sample 20]       the optional part, run with it
  long sweeps         shortened with --max-runs (SHORTENED below, with the full length)
"""
import glob
import os
import re
import shlex
import shutil
import sqlite3
import subprocess
import sys
import tempfile
import time

PROGRAMS = ("hexclimb", "build/hexclimb", "make", "sqlite3", "xdg-open", "chromium", "for")

# Commands that cannot run here, and why.  Key: a regular expression on the command.
SKIP = {
    r"^make ": "a make target: the set-up commands themselves (make demo: install, build and the 40-run demo; "
               "make test: the whole suite, this test included); checked instead that the Makefile has the target "
               "(make -n)",
    r"^scripts/slurm-array\.sh ": "a cluster submission (sbatch); tests/cluster.test.sh runs it on a private SLURM "
                                  "cluster; checked instead that the script answers --help",
    r"^chromium ": "headless Chromium on a view page (abs/path placeholder); tests/view.test.sh runs it on a real page",
    r"^xdg-open ": "opens a browser; checked instead that the file it opens was written",
}

# Shipped sweeps too long for the test: cut to their first runs (--max-runs), and how long in full.
SHORTENED = {
    "configs/sweeps/pole_ledge_side.toml": (2, "long sweep (156 runs, about 2 min on 2 threads)"),
    "configs/sweeps/beam.toml": (2, "long sweep (960 runs, about 8 min on 2 threads)"),
    "configs/sweeps/corner.toml": (2, "long sweep (340 runs, about 2 min on 2 threads)"),
    "configs/sweeps/demo.toml": (2, "long sweep (40 whole pole -> ledge runs, about 2.5 min on 2 threads)"),
    "configs/sweeps/pole_rim.toml": (2, "long sweep (135 runs, about 50 s on 2 threads)"),
    "configs/sweeps/pole_ledge_map.toml": (2, "long sweep (352 runs, about 6 min on 2 threads)"),
    "configs/sweeps/pole_ledge_tilt.toml": (2, "long sweep (70 runs, about 100 s on 2 threads)"),
    "configs/sweeps/pole_friction.toml": (2, "long sweep (110 runs)"),
    "configs/sweeps/pole_adaptive.toml": (2, "long adaptive sweep of pole climbs"),
}

# The small walk sweep the fixtures store twice (as tests/python_recipes.test.sh does).
TINY_SWEEP = open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "data", "tiny_walk_sweep.toml.in")).read()


def commands_of(path):
    """(line number, command) of every command in the page's command blocks."""
    out, lang, block, n0 = [], None, None, 0
    with open(path, encoding="utf-8") as f:
        lines = f.read().split("\n")
    for n, line in enumerate(lines, 1):
        s = line.strip()
        if s.startswith("```"):
            if block is None:
                lang, block = s[3:].strip(), []
            else:
                out += logical(block, lang)
                block = None
            continue
        if block is not None:
            block.append((n, line))
    return out


def logical(block, lang):
    joined, cur, start = [], "", 0
    for n, line in block:
        s = line.strip()
        if not cur and (not s or s.startswith("#")):
            continue
        if not cur:
            start = n
        if s.endswith("\\"):
            cur += s[:-1].rstrip() + " "
            continue
        joined.append((start, cur + s))
        cur = ""
    if lang in ("sh", "bash"):
        return joined
    if lang == "" and joined and first_word(joined[0][1]) in PROGRAMS:
        return joined
    return []


def first_word(cmd):
    w = cmd.split()[0] if cmd.split() else ""
    return "scripts/" if w.startswith("scripts/") else w


def db_of(cmd, cwd):
    m = re.search(r"--db\s+(\S+)", cmd)
    return os.path.join(cwd, m.group(1)) if m else None


def substitute(cmd, cwd, notes):
    c = cmd
    c = re.sub(r"\[(--[^\]]+)\]", r"\1", c)
    c = c.replace("/tmp/", os.path.join(cwd, "tmp") + "/")
    c = c.replace("NAME-OR-ID", "new").replace("NAME_OR_ID", "new")
    if "3f2a9c" in c:
        db = db_of(c, cwd)
        con = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
        own = "parent IS NULL"  # a sweep's own run, not a margin's evaluation
        row = con.execute(f"SELECT key FROM runs WHERE success = 1 AND {own} ORDER BY key LIMIT 1").fetchone() or \
            con.execute(f"SELECT key FROM runs WHERE {own} ORDER BY key LIMIT 1").fetchone()
        con.close()
        c = c.replace("3f2a9c", row[0])
    m = re.match(r"^(build/)?hexclimb sweep (\S+)", c)
    if m and m.group(2) in SHORTENED and "--max-runs" not in c:
        k, why = SHORTENED[m.group(2)]
        c = re.sub(r"(hexclimb sweep \S+)", r"\1 --max-runs %d" % k, c, count=1)
        notes.append(f"--max-runs {k}: {why}")
    return c


def run(cmd, cwd, env, timeout=150):
    t0 = time.monotonic()
    p = subprocess.run(["bash", "-c", cmd], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    return p, time.monotonic() - t0


def check_links(pages, root):
    bad = []

    def anchors(path):
        out = set()
        with open(path, encoding="utf-8") as f:
            for line in f:
                m = re.match(r"#+\s+(.*)", line)
                if m:
                    out.add(re.sub(r"[^\w\- ]", "", m.group(1).strip().lower()).replace(" ", "-"))
        return out

    for p in pages:
        with open(p, encoding="utf-8") as f:
            text = f.read()
        for m in re.finditer(r"\]\(([^)\s]+)\)", text):
            target = m.group(1)
            if re.match(r"^[a-z]+:", target):
                continue
            f_, _, a = target.partition("#")
            fp = os.path.normpath(os.path.join(os.path.dirname(p), f_)) if f_ else p
            if not os.path.exists(os.path.join(root, fp)):
                bad.append(f"{p}: link to {target}: no such file")
            elif a and (os.path.isdir(fp) or a not in anchors(fp)):
                bad.append(f"{p}: link to {target}: no such heading")
    return bad


def main():
    hexclimb = os.path.realpath(sys.argv[1])
    args = sys.argv[2:]
    listing = "--list" in args
    only = [args[i + 1] for i, a in enumerate(args[:-1]) if a == "--page"]
    root = os.getcwd()
    pages = ["README.md"] + sorted(glob.glob("docs/*.md"))
    failures = []

    with open("README.md", encoding="utf-8") as f:
        readme = f.read()
    if not readme.split("\n")[2:6] == ["```", "make demo    # installs dependencies, builds, runs a small sweep into "
                                       "results/ and writes its report",
                                       "make test    # installs dependencies, builds, runs the whole test suite", "```"]:
        failures.append("README.md no longer starts with its set-up commands `make demo` and `make test`")
    failures += check_links(pages, root)

    cmds, seen = [], set()
    for p in pages:
        if only and p not in only:
            continue
        for n, c in commands_of(p):
            if c not in seen:
                seen.add(c)
                cmds.append((f"{p}:{n}", c))
    if listing:
        for where, c in cmds:
            print(f"{where}: {c}")
        return 0

    tmp = tempfile.mkdtemp(prefix="hexclimb-docs.")
    try:
        for d in ("configs", "scripts", "tests", "analysis"):
            os.symlink(os.path.join(root, d), os.path.join(tmp, d))
        for d in ("build", "bin", "results", "tmp"):
            os.mkdir(os.path.join(tmp, d))
        for d in ("build", "bin"):
            os.symlink(hexclimb, os.path.join(tmp, d, "hexclimb"))
        env = dict(os.environ, PATH=os.path.join(tmp, "bin") + os.pathsep + os.environ.get("PATH", ""),
                   HEXCLIMB=os.path.join(tmp, "bin", "hexclimb"))
        t_start = time.monotonic()

        # Fixtures.
        fixtures = []
        for name, seed in (("old", 5), ("new", 6)):
            with open(os.path.join(tmp, f"{name}.toml"), "w") as f:
                f.write(TINY_SWEEP.replace("@NAME@", name).replace("@SEED@", str(seed))
                        .replace("@SCENARIO@", "configs/scenarios/walk.toml"))
            fixtures.append(f"hexclimb sweep {name}.toml --db results/x.sqlite -j 2 --progress-interval 600")
        shutil.copy(os.path.join(tmp, "new.toml"), os.path.join(tmp, "SWEEP.toml"))
        fixtures += [f"sqlite3 results/x.sqlite \".backup '{c}'\"" for c in
                     ("x.sqlite", "A.sqlite", "B.sqlite", "results/walk_friction.sqlite")]
        # A tenth of the demo (runs 8, 18, 28, 38: level, tilt, the gap and side), so that it holds runs that
        # move and succeed (its first runs lie above level's reach: unreachable at time 0).
        fixtures += ["hexclimb sweep configs/sweeps/demo.toml --db results/demo.sqlite -j 2 --shard 8/10 "
                     "--progress-interval 600",
                     "hexclimb report --db results/demo.sqlite --out results/demo/report --views 1"]
        for c in fixtures:
            p, dt = run(c, tmp, env)
            if p.returncode != 0:
                print(f"FAIL: fixture `{c}` exited {p.returncode}\n{p.stderr[-2000:]}", file=sys.stderr)
                return 1
        print(f"fixtures made in {time.monotonic() - t_start:.1f} s")

        ran = skipped = 0
        for where, cmd in cmds:
            w = first_word(cmd)
            skip = next((why for rx, why in SKIP.items() if re.search(rx, cmd)), None)
            if skip is not None:
                skipped += 1
                check = None
                if w == "make":
                    check = ["make", "-n", "-s", "-C", root, cmd.split()[1]]
                elif w == "scripts/":
                    check = [os.path.join(root, cmd.split()[0]), "--help"]
                elif w == "xdg-open":
                    target = os.path.join(tmp, shlex.split(cmd, comments=True)[1])
                    if not os.path.isfile(target):
                        failures.append(f"{where}: `{cmd}`: {target} was not written by the commands before it")
                if check:
                    cp = subprocess.run(check, cwd=tmp, env=env, capture_output=True, text=True)
                    if cp.returncode != 0:
                        failures.append(f"{where}: `{cmd}`: its check `{' '.join(check)}` exited {cp.returncode}: "
                                        f"{cp.stderr.strip()[-500:]}")
                print(f"skip {where}: {cmd}\n     ({skip})")
                continue
            if w not in PROGRAMS and w != "scripts/":
                failures.append(f"{where}: `{cmd}`: no rule for a command starting with `{w}` "
                                "(run it in tests/docs_commands.py or skip it there with the reason)")
                continue
            notes = []
            try:
                c = substitute(cmd, tmp, notes)
            except Exception as e:  # a placeholder that cannot be filled is a failure too
                failures.append(f"{where}: `{cmd}`: cannot fill in its placeholders: {e}")
                continue
            try:
                p, dt = run(c, tmp, env)
            except subprocess.TimeoutExpired:
                failures.append(f"{where}: `{c}` took more than 150 s")
                continue
            ran += 1
            print(f"ok {dt:5.1f} s {where}: {c}" + "".join(f"\n     ({n})" for n in notes)
                  if p.returncode == 0 else f"FAIL {where}: {c}")
            if p.returncode != 0:
                failures.append(f"{where}: `{c}` exited {p.returncode}:\n{p.stderr.strip()[-1500:]}")
        print(f"{ran} commands run, {skipped} skipped, {len(cmds)} in all, in {time.monotonic() - t_start:.0f} s")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)

    for f_ in failures:
        print("FAIL: " + f_, file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
