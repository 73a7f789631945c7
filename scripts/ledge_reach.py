#!/usr/bin/env python3
"""Measures how far each pole -> ledge variant reaches, past the variant rule (issue 33's protocol).

    scripts/ledge_reach.py [--hexclimb build/hexclimb] [--jobs 2] [--variant tilt|level|both]
                           [--keys] [--sim] [--friction 1.0]

For each variant the script forces it (ledge.variant, ledge.rule = "bypass", pole.start = "top")
at every delta/a of its grid and runs `hexclimb check` (the kinematic dry run and the statics):

  clean        every pose reachable, within the stops, the links clear (>= 0 mm), mu* finite and <= 2
  unbuildable  the law finds no way on (its reason, the constraint it names)
  collision    a link meets an obstacle, the body or another leg in the dry run (where, how deep)
  unreachable  a foothold beyond the leg's reach;  past_stop  a joint past its stop
  mu*          the statics need more than 2.0 (or cannot stand: inf)

The limit is the first delta/a (going away from the pole's top) that is not clean, or, with --sim
(the dynamics, noise-free, from the top, at --friction, wherever the dry run is clean), whose run
does not succeed.  With --keys the script then scans the law's geometric keys over their declared ranges at that delta/a and
counts the combinations that build clean: 0 of N says the constraint binds over the whole key
grid, not only at the law's chosen values; with --sim every clean combination is run too.
Everything it prints is measured; nothing is read from the rule.
"""
import argparse
import concurrent.futures as cf
import itertools
import json
import os
import subprocess
import sys

SCENARIO = "configs/scenarios/pole_ledge.toml"
GRID = {
    "tilt": [0.02, 0.05, 0.1, 0.15, 0.2, 0.25, 0.28, 0.3, 0.32, 0.33, 0.34, 0.35, 0.36, 0.37, 0.38, 0.39, 0.4, 0.41, 0.42, 0.45, 0.5, 0.6, 0.8, 1.0, 1.2, 1.35],
    "level": [0.0, -0.02, -0.04, -0.06, -0.07, -0.08, -0.09, -0.1, -0.12, -0.15, -0.2, -0.3, -0.4, -0.5, -0.6],
}
# The law's geometric keys and the grid scanned over their declared ranges (hexclimb params).
KEYS = {
    "tilt": {
        "ledge.tilt_pitch_deg": [20, 30, 40],
        "ledge.tilt_shift_m": [-0.1, -0.02, 0.1],
        "ledge.tilt_rear_h": [0.3, 0.5, 0.7],
        "ledge.tilt_rear_beyond_m": [0.05, 0.15, 0.3],
        "ledge.tilt_hold_below_m": [0.06, 0.12, 0.2],
    },
    # The level law's crossing keys (experiments/manoeuvres/pole_ledge.cpp); its start, the top
    # stance, is the climb onto the top's and is the same for every value of them.
    "level": {
        "ledge.level_near_m": [0.04, 0.08, 0.15, 0.25],
        "ledge.level_rim_m": [0.0, 0.03, 0.06],
        "ledge.level_body_h": [0.14, 0.18, 0.25, 0.35],
        "ledge.level_step_m": [0.1, 0.15, 0.25],
    },
}


def check(hexclimb, sets):
    args = [hexclimb, "check", SCENARIO]
    for k, v in sets.items():
        args += ["--set", f"{k}={v}"]
    out = subprocess.run(args, capture_output=True, text=True)
    text = out.stdout + out.stderr
    if out.returncode != 0 and "stage" not in text:
        return {"verdict": "error", "detail": text.strip().splitlines()[-1] if text.strip() else f"rc {out.returncode}"}
    unreach = stop = 0
    mu = 0.0
    clear, where = None, ""
    for line in text.splitlines():
        f = line.split()
        if len(f) > 10 and f[1].isdigit():
            unreach += int(f[2])
            stop += int(f[3])
            m = float("inf") if f[10] == "inf" else float(f[10])
            mu = max(mu, m)
            c = float(f[11])
            if clear is None or c < clear:
                clear, where = c, f[0] + ": " + " ".join(f[13:]).split(" at ")[0]
    built = "cannot be built" not in text
    r = {"unreachable": unreach, "past_stop": stop, "mu": mu, "clearance_m": clear, "closest": where}
    if not built:
        reason = [l for l in text.splitlines() if "cannot be built" in l][0]
        r.update(verdict="unbuildable", detail=reason.split("): ", 1)[-1])
    elif unreach:
        r.update(verdict="unreachable", detail=f"{unreach} samples beyond reach")
    elif stop:
        r.update(verdict="past_stop", detail=f"{stop} samples past a stop")
    elif clear is not None and clear < 0:
        r.update(verdict="collision", detail=f"{where} ({clear * 1000:.0f} mm)")
    elif mu > 2.0:
        r.update(verdict="mu*", detail=f"mu* = {mu}")
    else:
        r.update(verdict="clean", detail=f"clearance {clear * 1000:.0f} mm ({where}), mu* {mu:.3f}")
    return r


def sim(hexclimb, sets):
    args = [hexclimb, "sim", SCENARIO, "--seed", "0", "--json"]
    for k, v in sets.items():
        args += ["--set", f"{k}={v}"]
    out = subprocess.run(args, capture_output=True, text=True)
    try:
        j = json.loads(out.stdout)
    except json.JSONDecodeError:
        return f"error: {(out.stderr or out.stdout).strip()[-200:]}"
    if j.get("success"):
        return f"success ({j.get('sim_time_s', 0):.0f} s simulated)"
    return f"{j.get('failure_mode')} at {j.get('failure_stage')}"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--hexclimb", default="build/hexclimb")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--variant", default="both", choices=["tilt", "level", "both"])
    ap.add_argument("--keys", action="store_true", help="scan the law's keys at the limit")
    ap.add_argument("--keys-at", default="", help="comma-separated delta/a values to scan the keys at (default: the limit)")
    ap.add_argument("--sim", action="store_true", help="run the dynamics wherever the dry run is clean (the reach then needs both)")
    ap.add_argument("--friction", type=float, default=1.0)
    a = ap.parse_args()
    os.chdir(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
    pool = cf.ThreadPoolExecutor(a.jobs)
    for variant in (["tilt", "level"] if a.variant == "both" else [a.variant]):
        base = {"pole.start": "top", "ledge.variant": variant, "ledge.rule": "bypass"}
        grid = GRID[variant]
        res = list(pool.map(lambda d: check(a.hexclimb, {**base, "ledge.delta_a": d}), grid))
        print(f"## {variant}: the dry run and the statics, the rule bypassed, from the top"
              + (f"; the dynamics noise-free at k_f {a.friction} where the dry run is clean" if a.sim else ""))
        fr = {"contact.friction": a.friction}
        dyn = {}
        if a.sim:
            clean = [d for d, r in zip(grid, res) if r["verdict"] == "clean"]
            dyn = dict(zip(clean, pool.map(lambda d: sim(a.hexclimb, {**base, **fr, "ledge.delta_a": d}), clean)))
        limit = inside = None
        for d, r in zip(grid, res):
            ran = dyn.get(d, "")
            print(f"  delta/a {d:+.2f}  {r['verdict']:<12} {r['detail']}" + (f"  -> {ran}" if ran else ""))
            ok = r["verdict"] == "clean" and (not a.sim or ran.startswith("success"))
            if not ok and limit is None:
                limit = d
            if limit is None:
                inside = d
        if limit is None:
            print("  clean over the whole grid")
            continue
        r = res[grid.index(limit)]
        why = f"{r['verdict']}: {r['detail']}" if r["verdict"] != "clean" else f"the dry run is clean ({r['detail']}) but the run fails: {dyn.get(limit)}"
        print(f"  -> reach: to {inside:+.2f}; first failing at {limit:+.2f} ({why})")
        for at in ([float(x) for x in a.keys_at.split(",")] if a.keys_at else [limit] if a.keys else []):
            scan(a, pool, base, variant, at)
        sys.stdout.flush()


def scan(a, pool, base, variant, limit):
    names = list(KEYS[variant])
    combos = [dict(zip(names, vals)) for vals in itertools.product(*KEYS[variant].values())]
    rs = list(pool.map(lambda c: check(a.hexclimb, {**base, "ledge.delta_a": limit, **c}), combos))
    counts = {}
    for r in rs:
        counts[r["verdict"]] = counts.get(r["verdict"], 0) + 1
    print(f"  keys at {limit:+.2f}: {len(combos)} combinations of " + ", ".join(f"{k} {v}" for k, v in KEYS[variant].items()))
    print("    " + ", ".join(f"{v} {n}" for v, n in sorted(counts.items(), key=lambda x: -x[1])))
    reasons = {}
    for r in rs:
        if r["verdict"] != "clean":
            key = r["verdict"] + ": " + (r["detail"].split(" at ")[0] if r["verdict"] == "collision" else r["detail"])[:110]
            reasons[key] = reasons.get(key, 0) + 1
    for k, n in sorted(reasons.items(), key=lambda x: -x[1])[:8]:
        print(f"    {n:4d}  {k}")
    clean = [c for c, r in zip(combos, rs) if r["verdict"] == "clean"]
    for c in clean[:20]:
        line = "    clean: " + " ".join(f"{k.split('.')[-1]}={v}" for k, v in c.items())
        if a.sim:
            line += "  -> " + sim(a.hexclimb, {**base, "ledge.delta_a": limit, "contact.friction": a.friction, **c})
        print(line)


if __name__ == "__main__":
    main()
