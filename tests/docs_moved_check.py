#!/usr/bin/env python3
"""Checks that nothing was lost when text moved out of README.md into docs/*.md.

  python3 tests/docs_moved_check.py [REF]     (from the source root; REF defaults to HEAD)

Every line of REF:README.md that lies in a fenced block (a command, a sweep file, the
layout) and every line that bears a figure (any digit) must appear, as a whole line
(surrounding white space ignored), in README.md or in one of docs/*.md of the working
tree.  The lines changed on purpose are listed below with the reason.  Run it after
moving text, and after merging README edits made elsewhere (REF = the branch they were
made on), to see that they reached the page their section now lives on.  Exit 1 and the
missing lines (with their line number in the old README) when anything is missing.
"""
import glob
import os
import subprocess
import sys

# Old lines replaced on purpose: line text (stripped) -> why.
CHANGED = {
    "1.1 is what stronger drives give.  Cost per run (`farm-bench`, median, whole process with the press":
        "the corner's cost per run is measured with hexclimb's own commands now (docs/manoeuvres.md)",
    "design): 0.95 s CPU for the default `climb_ratio` 2.0 (42.5 s simulated), 0.68 s for 1.75 (29 s).":
        "the corner's cost per run is measured with hexclimb's own commands now (docs/manoeuvres.md)",
    "docs/        design records (onto-top/: pole.top_plan designs with what the dry run says of them)":
        "the layout's docs/ line names the documentation pages too",
    "docs/        pages of the documentation (above); design records (onto-top/: pole.top_plan designs with what the dry run says of them)":
        "issue 34: the superseded onto-top design records were removed (the search aids moved to tools/design/onto-top-search/)",
}


def lines_to_keep(text):
    fenced = False
    for n, line in enumerate(text.split("\n"), 1):
        s = line.strip()
        if s.startswith("```"):
            fenced = not fenced
            continue
        if s and (fenced or any(c.isdigit() for c in s)):
            yield n, s


def main():
    ref = sys.argv[1] if len(sys.argv) > 1 else "HEAD"
    root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
    os.chdir(root)
    old = subprocess.run(["git", "show", ref + ":README.md"], capture_output=True, text=True, check=True).stdout
    pages = ["README.md"] + sorted(glob.glob("docs/*.md"))
    have = set()
    for p in pages:
        with open(p, encoding="utf-8") as f:
            have.update(l.strip() for l in f)
    checked, missing, changed = 0, [], 0
    for n, s in lines_to_keep(old):
        checked += 1
        if s in have:
            continue
        if s in CHANGED:
            changed += 1
            continue
        missing.append((n, s))
    for n, s in missing:
        print(f"missing: {ref}:README.md:{n}: {s}")
    unused = [s for s in CHANGED if s not in dict((t, 1) for _, t in lines_to_keep(old))]
    print(f"{checked} lines of {ref}:README.md checked against {len(pages)} pages: "
          f"{checked - len(missing) - changed} found, {changed} changed on purpose, {len(missing)} missing"
          + (f" ({len(unused)} listed changes not in {ref})" if unused else ""))
    return 1 if missing else 0


if __name__ == "__main__":
    sys.exit(main())
