#!/usr/bin/env python3
"""search-corner-statics.py [ITERS] [SEED] [extra --set k=v ...]: (1+1) local search of the corner's
programme keys against the dry run alone (`hexclimb check`: reach, joint stops, IK jumps,
clearance, and the statics' mu* per stage) -- no dynamics.  Score (minimised): the largest mu*
over the stages, plus penalties for unreachable samples, joint stops, jumps > 30 deg and
clearance under $CLEARANCE (10 mm) and |alpha| over $ALPHA_MAX deg.  Prints the best keys as --set arguments.

search-corner-statics.py --de GENERATIONS [SEED] [extra --set k=v ...]: the same score minimised by a
differential evolution (scipy; population 10 per key, seeded with the scenario's keys) over the ranges
below.  The shipped 90-deg keys come from such a DE (40 generations, seed 1, ALPHA_MAX=75, its penalties
counted once per violated constraint and stage rather than per sample: mu* 1.80 -> 1.39, about 17 min on
one core), rounded to 4 digits."""
import os, random, re, subprocess, sys
HEX = os.environ.get('HEXCLIMB', os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), 'build', 'hexclimb'))
SC = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), 'configs', 'scenarios', 'corner.toml')
KEYS = {  # key: (lo, hi, step)
    'corner.foot_span': (0.16, 0.32, 0.01), 'corner.belly_clearance': (0.015, 0.08, 0.01), 'corner.h0': (0.15, 0.35, 0.01),
    'corner.k_front1': (0, 8, 0.5), 'corner.k_rear2': (2, 7, 0.25), 'corner.k_middle3_a': (0.2, 0.8, 0.03),
    'corner.k_front4': (2, 11, 0.5), 'corner.k_rear5': (-2, 4, 0.5), 'corner.k_middle6': (-2, 8, 0.5),
    'corner.climb_x_star': (0.015, 0.05, 0.003), 'corner.middle_gap': (0, 0.2, 0.02),
    'corner.ground_x_star': (0.0, 0.15, 0.01), 'corner.ground_foot_span': (0.15, 0.3, 0.01),
    'corner.ground_middle_ahead': (-0.05, 0.15, 0.01),
}
CLR = float(os.environ.get('CLEARANCE', '0.01'))   # m, least clearance wanted in the dry run
AMAX = float(os.environ.get('ALPHA_MAX', '90'))    # deg, largest |alpha| wanted (the stops are at 80 deg)
def run(x, extra):
    cmd = ['nice', HEX, 'check', SC] + sum((['--set', a] for a in extra), [])
    for k, v in x.items(): cmd += ['--set', f'{k}={v:.5f}']
    o = subprocess.run(cmd, capture_output=True, text=True)
    if o.returncode != 0: return 1e9, o.stderr.strip()[:120]
    worst, pen, info = 0.0, 0.0, ''
    for line in o.stdout.splitlines():
        p = line.split()
        if len(p) < 12 or not re.match(r'^\d+$', p[1]): continue
        unr, stop = int(p[2]), int(p[3])
        alpha = float(p[6]); jump = float(p[8]); mu = p[10]; clr = float(p[11])
        mu = 50.0 if mu == 'inf' else float(mu)
        worst = max(worst, mu)
        pen += 10 * unr + 5 * stop + (20 if jump > 30 else 0) + (max(0.0, CLR - clr) * 2000) + max(0.0, alpha - AMAX) * 0.5
    return worst + pen, f'mu*max {worst:.4f} pen {pen:.2f}'
def defaults():
    out = subprocess.run([HEX, 'params', SC], capture_output=True, text=True).stdout
    cur = {}
    for line in out.splitlines():
        q = line.split()
        if q and q[0] in KEYS: cur[q[0]] = float(q[1])
    return cur
def main_de():
    import numpy as np
    from scipy.optimize import differential_evolution
    gens = int(sys.argv[2])
    seed = int(sys.argv[3]) if len(sys.argv) > 3 else 1
    extra = sys.argv[4:]
    names = list(KEYS)
    cur = defaults()
    best = [1e18]
    def score(v):
        s, info = run(dict(zip(names, v)), extra)
        if s < best[0]:
            best[0] = s
            print(f'{s:.4f}', info, ' '.join(f'--set {k}={x:.4f}' for k, x in zip(names, v)), flush=True)
        return s
    x0 = np.array([min(max(cur[k], KEYS[k][0]), KEYS[k][1]) for k in names])
    res = differential_evolution(score, [KEYS[k][:2] for k in names], maxiter=gens, popsize=10, seed=seed, x0=x0,
                                 polish=False, tol=0)
    print('BEST', res.fun)
    print(' '.join(f'--set {k}={x:.4f}' for k, x in zip(names, res.x)))
def main():
    if len(sys.argv) > 1 and sys.argv[1] == '--de':
        return main_de()
    iters = int(sys.argv[1]) if len(sys.argv) > 1 else 200
    rng = random.Random(int(sys.argv[2]) if len(sys.argv) > 2 else 1)
    extra = sys.argv[3:]
    default = defaults()  # the scenario's keys, read once
    x = {}
    best, info = run(x, extra)
    print('start', best, info, flush=True)
    for it in range(iters):
        y = dict(x)
        for k in rng.sample(list(KEYS), rng.choice([1, 1, 2, 3])):
            lo, hi, st = KEYS[k]
            cur = y.get(k, None)
            if cur is None: cur = (lo + hi) / 2 if rng.random() < 0.3 else None
            if cur is None: cur = default[k]
            y[k] = min(hi, max(lo, round((cur + rng.choice([-1, 1]) * st * rng.choice([1, 1, 2, 4])) / st) * st))
        s, inf = run(y, extra)
        if s <= best:
            best, x, info = s, y, inf
            print(it, f'{best:.4f}', info, ' '.join(f'--set {k}={v:g}' for k, v in sorted(x.items())), flush=True)
    print('BEST', best, info)
    print(' '.join(f'--set {k}={v:g}' for k, v in sorted(x.items())))
main()
