#!/usr/bin/env python3
"""Design aid for stages of the onto-top plan (configs/plans/onto_top.plan): its roll over the rim
(t_roll4.tmpl: onto_top.110-120) and the move over the disc (t_mid.tmpl: onto_top.121-128) were found with it.

A coordinate-wise local search over the free numbers of a few plan stages, each candidate
evaluated through tools/design/onto-top-plan.py's evaluate() (hexclimb check + hexclimb statics).

    tools/design/onto-top-search/search_end.py BASE.plan TAIL.tmpl [--upto N] [--iters N] [--random N] [--hold] [--out BEST]

BASE.plan: the stages before the ones searched (comment lines '#' ignored); with --upto N only its
first N stages (so a record can serve as the base of its own later stages).
TAIL.tmpl: the stages searched, with free numbers written {name:start:lo:hi:step}, e.g.
    body {X:-0.15:-0.25:0.0:0.02} {Z:0.15:0.1:0.3:0.02} 90;
A line '#free {name:...}' declares a free number used only in {=EXPR}.  A number written plain is fixed; {name} repeats a free number, {-name} its negative, {180-name}
180 minus it (mirrored legs), {=EXPR} a python expression of the free numbers (e.g. {=r*math.cos(math.radians(th))}).  Lines starting with '#' are ignored.
Top footholds beyond --disc are penalised (the dry run does not test it).
Score per tail stage (and the hold, if --hold): penalties for unreachable samples, samples past a
stop, IK jumps above --jump (default 15 deg), clearance below --clear (default 12 mm; the limit is 10),
`hexclimb check`'s alpha-axis and off-support flags,
mu* above --mu (default 0.7; the limit is 0.8), plus 0.2 mu* (so that among clean designs the one needing least friction wins).
Prints the best tail (numbers filled in) and its per-stage evaluation.
"""
import argparse, importlib.util, math, os, random, re, sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(HERE)))  # tools/design/onto-top-search/ -> the checkout
spec = importlib.util.spec_from_file_location('otp', os.path.join(ROOT, 'tools', 'design', 'onto-top-plan.py'))
otp = importlib.util.module_from_spec(spec)
spec.loader.exec_module(otp)

FREE = re.compile(r'\{(\w+):(-?[\d.]+):(-?[\d.]+):(-?[\d.]+):([\d.]+)\}')


def strip(text):
    return ' '.join(l for l in text.splitlines() if not l.strip().startswith('#'))


TIED = re.compile(r'\{(-?)(\w+)\}')


def num(x):
    t = f'{x:.4f}'.rstrip('0').rstrip('.')
    return '0' if t in ('', '-0') else t


def fill(tmpl, vals):
    # {name:start:lo:hi:step} is a free number; {name} / {-name} repeats it (or its negative),
    # and {180-name} gives 180 minus it (a mirrored polar angle).
    out = FREE.sub(lambda m: num(vals[m.group(1)]), tmpl)
    out = re.sub(r'\{=([^}]+)\}', lambda m: num(eval(m.group(1), {'math': math}, dict(vals))), out)
    out = re.sub(r'\{180-(\w+)\}', lambda m: num(180 - vals[m.group(1)]), out)
    return TIED.sub(lambda m: num(-vals[m.group(2)] if m.group(1) else vals[m.group(2)]), out)


def stage_penalty(r, a):
    p = 0.0
    if r['unreachable']:
        p += 100 + r['unreachable']
    if r['past_stop']:
        p += 50 + r['past_stop']
    p += 2 * max(0.0, r['jump'] - a.jump)
    c = r['clearance'] * 1000
    p += 3 * max(0.0, a.clear - c)
    # `hexclimb check`'s flags: a standing foot's target near its hip's alpha axis, a foot off its support
    if 'ALPHA AXIS' in r.get('flags', ''):
        p += 30
    if 'OFF ITS SUPPORT' in r.get('flags', ''):
        p += 30
    mu = r.get('mu', float('inf'))
    if not math.isfinite(mu):
        p += 200
    else:
        p += 50 * max(0.0, mu - a.mu) + 0.2 * mu
    return p


def score(rows, nbase, ntail, a):
    s = 0.0
    names = [f'onto_top.{nbase + k + 1}' for k in range(ntail)] + (['hold'] if a.hold else [])
    for n in names:
        if n not in rows:
            return 1e9
        s += stage_penalty(rows[n], a)
    return s


TOP = re.compile(r'\btop\s+\d+\s+(-?[\d.]+)\s+(-?[\d.]+)')


def off_disc(text, rmax):
    """How far the `top` footholds' centres lie beyond rmax (the disc radius less one foot radius) [m].
    The dry run does not test that a foot meant for the top stands on the disc."""
    return sum(max(0.0, math.hypot(float(m.group(1)), float(m.group(2))) - rmax) for m in TOP.finditer(text))


def count_stages(text):
    return sum(1 for item in strip(text).split(';') if item.strip())


def report(rows, nbase, ntail, hold=True):
    names = [f'onto_top.{nbase + k + 1}' for k in range(ntail)] + (['hold'] if hold else [])
    out = []
    for n in names:
        r = rows[n]
        out.append(f"{n:12s} unreachable {r['unreachable']:3d} past_stop {r['past_stop']:3d} jump {r['jump']:6.1f} deg "
                   f"clearance {r['clearance'] * 1000:6.1f} mm  mu* {r.get('mu', float('nan')):.3f}  {r['closest'][:70]}")
    return '\n'.join(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('base')
    ap.add_argument('tail')
    ap.add_argument('--hexclimb', default=os.path.join(ROOT, 'build', 'hexclimb'))
    ap.add_argument('--scenario', default=os.path.join(ROOT, 'configs', 'scenarios', 'pole_climb.toml'))
    ap.add_argument('--upto', type=int, help='use only the first UPTO stages of BASE.plan')
    ap.add_argument('--iters', type=int, default=200, help='evaluations at most')
    ap.add_argument('--jump', type=float, default=15.0)
    ap.add_argument('--clear', type=float, default=12.0, help='clearance aimed at [mm] (the limit is 10)')
    ap.add_argument('--mu', type=float, default=0.7, help='mu* aimed at (the limit is 0.8)')
    ap.add_argument('--disc', type=float, default=0.225,
                    help='top footholds within this radius of the axis [m] (pole radius 0.24 less the foot radius 0.015)')
    ap.add_argument('--hold', action='store_true', help='score the final hold too')
    ap.add_argument('--random', type=int, default=0, help='random starts before the coordinate search')
    ap.add_argument('--seed', type=int, default=1)
    ap.add_argument('--out', help='write the best tail (filled) here')
    ap.add_argument('--set', action='append', default=[], metavar='KEY=VALUE',
                    help='a parameter for every evaluation (repeatable), e.g. drive.beta.u_max=64 to design with a drive reserve')
    a = ap.parse_args()
    random.seed(a.seed)
    base = strip(open(a.base).read())
    if a.upto is not None:
        base = ';'.join(i for i in base.split(';') if i.strip())
        base = ';'.join(base.split(';')[:a.upto]) + ';'
    lines = open(a.tail).read().splitlines()
    tmpl = '\n'.join(l for l in lines if not l.strip().startswith('#'))
    decl = '\n'.join(l for l in lines if l.strip().startswith('#free'))  # free numbers used only in {=EXPR}
    free = {}
    for m in FREE.finditer(decl + '\n' + tmpl):
        free[m.group(1)] = tuple(float(m.group(i)) for i in range(2, 6))
    nbase, ntail = count_stages(base), count_stages(fill(tmpl, {k: v[0] for k, v in free.items()}))
    cache = {}

    def ev(vals):
        key = tuple(round(vals[k], 5) for k in sorted(vals))
        if key in cache:
            return cache[key]
        plan = base + ' ' + strip(fill(tmpl, vals))
        try:
            rows = otp.evaluate(a.hexclimb, a.scenario, plan, a.set, '0.01')
        except SystemExit as e:
            print('error:', e, file=sys.stderr)
            cache[key] = (1e9, {})
            return cache[key]
        cache[key] = (score(rows, nbase, ntail, a) + 1e4 * off_disc(fill(tmpl, vals), a.disc), rows)
        return cache[key]

    cur = {k: v[0] for k, v in free.items()}
    best, rows = ev(cur)
    n = 1
    print(f'start score {best:.2f}', flush=True)
    for _ in range(a.random):
        cand = {k: random.uniform(v[1], v[2]) for k, v in free.items()}
        s, r = ev(cand)
        n += 1
        if s < best:
            best, rows, cur = s, r, cand
            print(f'[{n}] random {best:.2f}', flush=True)
    steps = {k: v[3] for k, v in free.items()}
    while n < a.iters and free:
        improved = False
        for k in free:
            lo, hi = free[k][1], free[k][2]
            for d in (+1, -1):
                while n < a.iters:
                    cand = dict(cur)
                    cand[k] = min(hi, max(lo, cur[k] + d * steps[k]))
                    if cand[k] == cur[k]:
                        break
                    s, r = ev(cand)
                    n += 1
                    if s < best - 1e-6:
                        best, rows, cur = s, r, cand
                        improved = True
                        print(f'[{n}] {k}={cur[k]:.4f} score {best:.2f}', flush=True)
                    else:
                        break
        if not improved:
            if all(steps[k] < free[k][3] / 7 for k in free):
                break
            steps = {k: v / 2 for k, v in steps.items()}
        if best < 0.2 * 5 * ntail and all(stage_penalty(rows[f'onto_top.{nbase + i + 1}'], a) < 1 for i in range(ntail)):
            pass
    filled = fill(tmpl, cur)
    print(f'best score {best:.2f} after {n} evaluations\n{filled}')
    if rows:
        print(report(rows, nbase, ntail))
    if a.out:
        open(a.out, 'w').write(filled + '\n')


if __name__ == '__main__':
    main()
