#!/usr/bin/env python3
"""Local search of pole-climb keys in the full dynamics, with the kinematic dry run as a
constraint: a design aid for the onto-top stages (the physics decides every outcome; this only
proposes programmes).  A candidate's score is the smallest failure time over FRICTIONS (1000 s
for a success) minus 20 s per unit of dry-run penalty (`hexclimb check` over onto_top.* and
hold: clearance below 4 mm (body - pole: 12 mm; thigh - body: 0), joint steps above 15 deg per
sample, samples past a joint stop, unreachable samples).  (1+2) search: two mutations of 1-3
keys per iteration, 2 processes.

  tools/design/search-onto-top-dynamics.py START KEYS ITERATIONS SEED
START: a file of `--set key=value` words (e.g. written from a sweep's [set] table) or a sweep
  TOML file whose [set] table is the start (e.g. configs/sweeps/pole_top_candidate.toml);
KEYS: comma-separated keys to vary (numeric);
environment: HEXCLIMB (default build/hexclimb), FRICTIONS (default "1.0"), EXTRA ("key=value ...").
Writes the best candidate to START.best.json and prints every improvement.
"""
import json, os, random, re, shlex, subprocess, sys, tomllib
from concurrent.futures import ThreadPoolExecutor

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
HEX = os.environ.get('HEXCLIMB', os.path.join(ROOT, 'build', 'hexclimb'))
SC = os.path.join(ROOT, 'configs', 'scenarios', 'pole_climb.toml')
FRICTIONS = [float(x) for x in os.environ.get('FRICTIONS', '1.0').split()]
EXTRA = sum((['--set', e] for e in os.environ.get('EXTRA', '').split()), [])
if len(sys.argv) != 5:
    sys.exit(__doc__)
start_file, keys, iters, seed = sys.argv[1], sys.argv[2].split(','), int(sys.argv[3]), int(sys.argv[4])


def toml_value(v):
    if isinstance(v, bool):
        return 'true' if v else 'false'
    if isinstance(v, str):
        return '"%s"' % v
    return repr(v)


if start_file.endswith('.toml'):
    with open(start_file, 'rb') as f:
        start = {k: toml_value(v) for k, v in tomllib.load(f).get('set', {}).items()}
else:
    words = shlex.split(open(start_file).read())
    start = dict(w.split('=', 1) for w in words[1::2])
for k in keys:
    if k not in start:
        sys.exit('%s: key %s is not set in the start; give it a value there first' % (start_file, k))


def set_args(v):
    return sum((['--set', '%s=%s' % kv] for kv in v.items()), []) + EXTRA


STAGE = re.compile(r'(\S+)\s+(\d+)\s+(\d+)\s+(\d+)\s+([-\d.]+) m\s+([-\d.]+) deg\s+([-\d.]+) deg\s+([-\d.na]+) m')


def dry_run_penalty(v):
    out = subprocess.run([HEX, 'check', SC] + set_args(v), capture_output=True, text=True).stdout
    p = 0.0
    for line in out.splitlines():
        m = STAGE.match(line)
        if not m or not (m.group(1).startswith('onto_top') or m.group(1) == 'hold'):
            continue
        clr = float(m.group(8)) if m.group(8) != 'nan' else 1.0
        need = 0.0 if 'thigh - body' in line else 0.012 if 'body - pole' in line else 0.004
        p += 10 * max(0, need - clr) + 0.005 * max(0, float(m.group(7)) - 15) + 0.002 * int(m.group(4)) + 0.05 * int(m.group(3))
    return p


def simulate(v, kf):
    out = subprocess.run([HEX, 'sim', SC] + set_args(v) + ['--set', 'contact.friction=%g' % kf, '--json'],
                         capture_output=True, text=True)
    try:
        r = json.loads(out.stdout)
    except json.JSONDecodeError:
        return -1e9, 'error: ' + out.stderr.strip()[:200]
    if r['success']:
        return 1e3, 'k_f %g success' % kf
    return r['failure_time_s'] or 0.0, 'k_f %g %s %s %.3f s' % (kf, r['failure_mode'], r['failure_stage'], r['failure_time_s'] or 0)


def score(v):
    p = dry_run_penalty(v)
    runs = [simulate(v, kf) for kf in FRICTIONS]
    return min(t for t, _ in runs) - 20 * p, '; '.join(m for _, m in runs) + '; dry-run penalty %.3f' % p


rng = random.Random(seed)
best = (score(start), start)
print('start', round(best[0][0], 3), best[0][1], flush=True)
pool = ThreadPoolExecutor(2)
for it in range(iters):
    cands = []
    for _ in range(2):
        c = dict(best[1])
        for k in rng.sample(keys, rng.randint(1, min(3, len(keys)))):
            span = 30 if k.endswith('_deg') else 0.15
            c[k] = '%.5f' % (float(c[k]) + rng.gauss(0, 0.09 * span))
        cands.append(c)
    for (s, msg), c in zip(pool.map(score, cands), cands):
        if s > best[0][0]:
            best = ((s, msg), c)
            print(it, round(s, 3), msg, flush=True)
            json.dump(c, open(start_file + '.best.json', 'w'), indent=1)
    if best[0][0] >= 1e3:
        break
print('final', round(best[0][0], 3), best[0][1])
print(' '.join('--set ' + shlex.quote('%s=%s' % kv) for kv in best[1].items()))
