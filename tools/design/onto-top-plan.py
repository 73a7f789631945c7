#!/usr/bin/env python3
"""Evaluate an onto-top plan (pole.top_plan) stage by stage: the dry run (`hexclimb check`:
reach, joint stops, IK jumps, link clearance, standing feet near their alpha axis or off their support), whether each `top` foothold lies on the disc, and the statics (`hexclimb statics`: the least
friction each stance needs), for the stages onto_top.1..N and the final hold.

Usage: tools/design/onto-top-plan.py PLANFILE [--hexclimb build/hexclimb] [--set key=value ...]
PLANFILE holds the plan's stages, one or more per line, ';'-separated; '#' starts a comment line.
The climb before the plan is the scenario's own (configs/scenarios/pole_climb.toml, pole.until = top,
pole.top_rearrange = false: the plan starts from the climbing stance).
"""
import argparse, re, subprocess, sys

def evaluate(hexclimb, scenario, plan, sets, sample):
    args = ['--set', 'pole.until=top', '--set', 'pole.top_rearrange=false', '--set', 'pole.top_plan=' + plan]
    for s in sets:
        args += ['--set', s]
    rows = {}
    chk = subprocess.run([hexclimb, 'check', scenario, '--sample', sample] + args, capture_output=True, text=True)
    if chk.returncode not in (0, 1) and not chk.stdout:
        sys.exit(chk.stderr.strip())
    pat = re.compile(r'(\S+)\s+(\d+)\s+(\d+)\s+(\d+)\s+(-?[\d.]+) m\s+([\d.]+) deg\s+([\d.]+) deg\s+(\S+)\s+(-?[\d.]+) m\s+(.*)')
    warn = re.compile(r'\s+(\S+): leg (\d) (?:at )?([\d.]+) mm( off its support)?$')
    for line in chk.stdout.splitlines():
        m = pat.match(line)
        if m and (m.group(1).startswith('onto_top') or m.group(1) == 'hold'):
            rows[m.group(1)] = dict(unreachable=int(m.group(3)), past_stop=int(m.group(4)), jump=float(m.group(7)),
                                    clearance=float(m.group(9)), closest=m.group(10), flags='')
        w = warn.match(line)
        if w and w.group(1) in rows:  # `check`'s warnings: a standing foot on its alpha axis, or off its support
            rows[w.group(1)]['flags'] += (f'  leg {w.group(2)} {w.group(3)} mm OFF ITS SUPPORT' if w.group(4)
                                          else f'  leg {w.group(2)} target {w.group(3)} mm FROM ITS ALPHA AXIS')
    st = subprocess.run([hexclimb, 'statics', scenario, '--sample-s', sample] + args, capture_output=True, text=True)
    for line in st.stdout.splitlines():
        p = line.split()
        if len(p) > 5 and p[1] in rows:
            rows[p[1]]['mu'] = float(p[5])
            rows[p[1]]['binding'] = ' '.join(p[7:])
    if not rows:
        sys.exit((chk.stderr or st.stderr).strip() or 'no onto_top stages in the programme')
    return rows

def off_disc(hexclimb, scenario, plan, sets):
    """Per stage (onto_top.N), the `top` footholds that lie off the top disc: a ball foot's centre must
    stand within pole.radius - robot.foot_radius of the axis (the dry run does not test it: a foot there
    hangs over the rim, and the statics may count it as standing on the rim's edge)."""
    args = sum((['--set', s] for s in sets), [])
    out = subprocess.run([hexclimb, 'params', scenario] + args, capture_output=True, text=True).stdout
    val = {q[0]: float(q[1]) for q in (l.split() for l in out.splitlines()) if len(q) > 1 and q[0] in ('pole.radius', 'robot.foot_radius')}
    limit = val['pole.radius'] - val['robot.foot_radius']
    flags = {}
    for n, stage in enumerate(plan.split(';'), start=1):
        w = stage.split()
        for i, word in enumerate(w):
            if word == 'top' and i + 3 < len(w):
                r = (float(w[i + 2]) ** 2 + float(w[i + 3]) ** 2) ** 0.5
                if r > limit + 1e-9:
                    flags[f'onto_top.{n}'] = f'OFF THE DISC: leg(s) {w[i + 1]} at {r:.4f} m from the axis (at most {limit:.3f})'
    return flags

def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('plan')
    ap.add_argument('--hexclimb', default='build/hexclimb')
    ap.add_argument('--scenario', default='configs/scenarios/pole_climb.toml')
    ap.add_argument('--sample', default='0.01', help='sampling period of the dry run and the statics [s]')
    ap.add_argument('--set', action='append', default=[])
    a = ap.parse_args()
    text = sys.stdin.read() if a.plan == '-' else open(a.plan).read()
    plan = ' '.join(l for l in text.splitlines() if not l.strip().startswith('#'))
    flags = off_disc(a.hexclimb, a.scenario, plan, a.set)
    for name, r in evaluate(a.hexclimb, a.scenario, plan, a.set, a.sample).items():
        print(f"{name:12s} unreachable {r['unreachable']:3d} past_stop {r['past_stop']:3d} jump {r['jump']:6.1f} deg "
              f"clearance {r['clearance'] * 1000:6.1f} mm  mu* {r.get('mu', float('nan')):.3f}  {r['closest'][:70]}{r['flags']}"
              + (f"  {flags[name]}" if name in flags else ''))

if __name__ == '__main__':
    main()
