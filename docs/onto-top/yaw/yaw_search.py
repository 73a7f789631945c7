#!/usr/bin/env python3
"""Design of the turn in place on the pole's side (the yaw from the climbing stance into the log roll's
key stance): a greedy over yaw increments.  Per increment (body pose P0 -> P1, six feet standing), each leg
in the order 6, 1, 4, 3, 2, 5 is re-placed, one at a time, if a candidate beats its present foothold:
candidates are screened with docs/onto-top/yaw/kin.py (joint margins over this move and the next, link clearances
against the pole, the body and the other legs, the swing's path, how many coming moves the foothold lasts,
a pull towards the key stance) and judged by the real dry run and statics (tools/design/onto-top-plan.py: 0
unreachable, 0 past a stop, IK jump <= 15 deg, clearance >= 10 mm, mu* <= 0.8, no alpha-axis or support
flag of `hexclimb check`).  A leg with no clean
candidate makes room first (the leg that blocks it steps, depth 2); a leg whose every step needs mu* > 0.8
is unlocked (unlock: the others re-placed, chosen by that step's mu*).  Then the body turns.

  HEX=build/hexclimb H6=-0.03 CHECKPOINT=out.plan docs/onto-top/yaw/yaw_search.py
environment: H6 (the body's height keeps leg 6's hip at H6 from the top; else Z0 -> Z1 linear in yaw),
  AXIS (a standing foot's least distance from its hip's alpha axis over the moves it stands through,
  default 0.015 m; docs/onto-top/logroll-v2.plan stages 1-85 are its output with AXIS=0.03, H6=-0.03, resumed
  once from its checkpoint at yaw -40),
  SCHED (yaws, 'from:to:step,...', default '0:-10:5,-10:-30:2.5,-30:-90:5'), X (body centre, -0.315),
  RESUME (go on from a plan file), CHECKPOINT (the clean plan so far is written there after every stage),
  TOP_BONUS, LEFT_UP, RIGHT_DOWN, ATTRACT, ATTRACT_TOP, LIFE_W, UNLOCK_LIFE (weights, see below).
docs/onto-top/logroll-full.plan stages 1-80 are its output with H6=-0.03 and the defaults (docs/onto-top/yaw/yaw_to_80.plan).
"""
import sys, os, importlib.util, math, itertools
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import kin
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))))  # docs/onto-top/yaw/ -> the checkout
spec = importlib.util.spec_from_file_location('otp', os.path.join(ROOT, 'tools', 'design', 'onto-top-plan.py'))
otp = importlib.util.module_from_spec(spec); spec.loader.exec_module(otp)
HEX = os.environ.get('HEX', os.path.join(ROOT, 'build', 'hexclimb'))
SC = os.path.join(ROOT, 'configs', 'scenarios', 'pole_climb.toml')

CLEAR, MU, JUMP = 0.010, 0.8, 15.0
# a standing foot must stay this far from its hip's alpha axis over the moves it stands through
# (there alpha is undefined: the pressed target crossing it swings alpha round, measured in onto_top.9
# of the first record); `hexclimb check` flags targets (press included) within 10 mm
AXIS = float(os.environ.get('AXIS', 0.015))
NEVAL = 0
LEFT_UP = float(os.environ.get('LEFT_UP', 0.5))  # left feet on the side: higher is better (they go up)
RIGHT_DOWN = float(os.environ.get('RIGHT_DOWN', 0.3))  # right feet 3, 5 lower, 1 round the near face
# the key stance of the log roll (docs/onto-top/logroll-to-90deg.plan stages 2-7): the feet are drawn
# towards it as the yaw grows (ATTRACT per metre, weighted by |yaw| / 90)
KEY = [('side', -0.53, 135.0), ('top', -0.05, 0.19), ('side', -0.63, 90.0), ('top', -0.17, 0.0), ('side', -0.53, 45.0),
       ('top', -0.05, -0.19)]
# a foothold that stays usable for more of the coming body moves is preferred (it need not step again soon)
FUTURE, LIFE_N, LIFE_W = [], 8, float(os.environ.get('LIFE_W', 0.4))
ATTRACT_TOP = float(os.environ.get('ATTRACT_TOP', 0.0))  # a foot on the top: drawn to its key foothold from the start
UNLOCK_LIFE = int(os.environ.get('UNLOCK_LIFE', 4))  # increments of life left below which a stuck leg is unlocked
ATTRACT = float(os.environ.get('ATTRACT', 0.5))
TOP_BONUS = float(os.environ.get('TOP_BONUS', 0.3))  # a left foot onto the top as soon as it can go there

def evaluate(plan):
    global NEVAL
    NEVAL += 1
    return otp.evaluate(HEX, SC, '; '.join(plan), [], '0.01')

def clean(r):
    return (r['unreachable'] == 0 and r['past_stop'] == 0 and r['jump'] <= JUMP and r['clearance'] >= CLEAR
            and r.get('mu', 9) <= MU and 'ALPHA AXIS' not in r.get('flags', '') and 'OFF ITS SUPPORT' not in r.get('flags', ''))

def axis_distance(leg, body, p):
    """Distance of the foot p from leg's alpha axis (the body normal through its attachment) [m]."""
    rel = kin.sub(kin.mtv(kin.body_R(body[2], body[3]), kin.sub(p, kin.centre(body))), kin.HIP[leg])
    return math.hypot(rel[0], rel[1])

def stage_rows(rows, n0, n1):
    return [rows.get(f'onto_top.{i}') for i in range(n0 + 1, n1 + 1)]

def foot_point(leg, f):
    return kin.side_point(leg, f[1], f[2]) if f[0] == 'side' else kin.top_point(leg, f[1], f[2])

def path_margin(leg, f, P0, P1, n=6):
    """Smallest joint margin along the body path P0 -> P1 with the foot at f; -1 if alpha jumps
    by more than 20 deg between samples (a foot passing under the hip off its leg plane)."""
    p = foot_point(leg, f)
    m, last = 9, None
    for i in range(n + 1):
        l = i / n
        body = tuple(a + (b - a) * l for a, b in zip(P0, P1))
        mi, q = kin.leg_margin(leg, body, p)
        if last is not None and abs(q[0] - last) > 20: return -1.0
        if axis_distance(leg, body, p) < AXIS: return -1.0
        last = q[0]
        m = min(m, mi)
    return m

def word(leg, f):
    return f"side {leg + 1} {f[1]:.3f} {f[2]:.1f}" if f[0] == 'side' else f"top {leg + 1} {f[1]:.3f} {f[2]:.3f}"

def swing_points(leg, fa, fb, lift=0.05):
    A, Bp = foot_point(leg, fa), foot_point(leg, fb)
    if fa[0] == 'top': n = (0.0, 0.0, 1.0)
    else:
        rad = (A[0], A[1], 0.0); L = math.hypot(A[0], A[1]); rad = (A[0] / L, A[1] / L, 0.0)
        n = rad if fb[0] == 'side' else tuple(v / math.sqrt(2) for v in (rad[0], rad[1], 1.0))
    pts = []
    for s in [i / 10 for i in range(1, 10)]:
        pts.append(tuple(A[i] + (Bp[i] - A[i]) * s + n[i] * lift * math.sin(math.pi * s) for i in range(3)))
    return pts

def score_foothold(leg, f, feet, P0, P1, P2, cap_m=0.35, cap_c=0.03, swing_feet=None):
    """(score, joint margin over P0->P1, clearance) of leg's foothold f with the other feet `feet`."""
    p = foot_point(leg, f)
    if kin.leg_margin(leg, P0, p)[0] < 0.025: return None
    m1 = path_margin(leg, f, P0, P1)
    if m1 < 0.025: return None
    m2 = path_margin(leg, f, P1, P2) if P2 else m1
    others = {o: foot_point(o, feet[o]) for o in range(6) if o != leg and feet[o] is not None}
    c = 9
    for l in (0.0, 0.5, 1.0):
        body = tuple(a + (b - a) * l for a, b in zip(P0, P1))
        c = min(c, kin.leg_clearance(leg, body, p, others)[0])
    if c < 0.0105: return None
    # the swing there from the current foothold
    sw, last = 9, None
    if swing_feet is not None:
        others = {o: foot_point(o, swing_feet[o]) for o in range(6) if o != leg and swing_feet[o] is not None}
    for q in ([] if f == feet[leg] else swing_points(leg, feet[leg], f)):
        mq, qq = kin.leg_margin(leg, P0, q)
        if last is not None and abs(qq[0] - last) > 20: return None
        last = qq[0]
        sw = min(sw, mq)
        if sw < 0.03: return None
        sw = min(sw, 3 * (kin.leg_clearance(leg, P0, q, others)[0] - 0.0105) + 0.03)
        if sw < 0.03: return None
    life = 0
    for Pf in FUTURE[:LIFE_N]:
        if kin.leg_margin(leg, Pf, p)[0] < 0.03 or kin.leg_clearance(leg, Pf, p, {})[0] < 0.0105: break
        life += 1
    w = min(abs(P0[3]) / 90.0, 1.0)
    bonus = -ATTRACT * w * math.dist(p, foot_point(leg, KEY[leg])) + LIFE_W * life / LIFE_N
    if f[0] == 'top': bonus += TOP_BONUS - ATTRACT_TOP * math.dist(p, foot_point(leg, KEY[leg]))
    elif kin.SIDE[leg] > 0: bonus += LEFT_UP * (f[1] + 0.4)
    elif leg in (2, 4): bonus += RIGHT_DOWN * (-f[1] - 0.4)
    else: bonus += RIGHT_DOWN * f[2] / 300.0
    return min(m1, cap_m) + 0.5 * min(m2, cap_m) + 0.02 * m1 + 4 * min(c - 0.010, cap_c) + 0.1 * min(sw, 0.2) + bonus, m1, c

def candidates(leg, feet, P0, P1, P2, allow_top, allow_side=True, nclear=80, swing_feet=None):
    out = []
    if allow_side:
        for zi in range(-90, -2, 2):
            for p in range(-40, 181, 5):
                out.append(('side', zi / 100, float(p)))
    if allow_top:
        for xi in range(-20, 21, 2):
            for yi in range(-20, 21, 2):
                x, y = xi / 100, yi / 100
                if x * x + y * y <= 0.20 ** 2: out.append(('top', x, y))
    pre = []
    for f in out:
        if kin.leg_margin(leg, P0, foot_point(leg, f))[0] < 0.025: continue
        m1 = path_margin(leg, f, P0, P1, n=3)
        if m1 < 0.025: continue
        m2 = path_margin(leg, f, P1, P2, n=3) if P2 else m1
        pre.append((min(m1, 0.35) + 0.5 * min(m2, 0.35), f))
    pre.sort(key=lambda t: -t[0])
    scored = []
    for _, f in pre[:nclear]:
        if f == feet[leg]: continue
        s = score_foothold(leg, f, feet, P0, P1, P2, swing_feet=swing_feet)
        if s: scored.append((s[0], f))
    scored.sort(key=lambda t: -t[0])
    return scored

def fmt(r):
    return (f"unr {r['unreachable']} stop {r['past_stop']} jump {r['jump']:.1f} clr {r['clearance']*1000:.0f}mm "
            f"mu {r.get('mu', float('nan')):.3f} {r['closest'][:60]}")

def body_word(P):
    return f"body {P[0]:.4f} {P[1]:.4f} {P[2]:g} yaw {P[3]:.3f}"

def checkpoint(plan):
    if os.environ.get('CHECKPOINT'):
        open(os.environ['CHECKPOINT'], 'w').write(';\n'.join(plan) + '\n')

ORDER = [5, 0, 3, 2, 1, 4]   # legs 6, 1, 4, 3, 2, 5: each foot moves into the room the one before left

def try_steps(plan, leg, cands, K, KMAX, log):
    tried, best = [], None
    for sc, f in cands:
        if len(tried) >= KMAX or (best and len(tried) >= K): break
        if any(g[0] == f[0] and abs(g[1] - f[1]) < 0.03 and abs(g[2] - f[2]) < (0.03 if f[0] == 'top' else 10) for g in tried):
            continue
        tried.append(f)
        trial = plan + [word(leg, f)]
        r = evaluate(trial)[f'onto_top.{len(trial)}']
        ok = clean(r)
        log(f"    try {word(leg, f):28s} py {sc:.3f}  {fmt(r)}{'  OK' if ok else ''}")
        if ok:
            s = sc + 5 * min(r['clearance'] - CLEAR, 0.02) + 0.3 * (MU - r['mu'])
            if not best or s > best[0]: best = (s, f, r)
    return best

def unlock(plan, feet, L, P0, P1, P2, allow, log, rounds=3):
    """A leg whose every step needs mu* > MU (the five others cannot hold the body): coordinate descent over
    single re-placements of the others (each clean), scored by the mu* of the locked leg's step after them.
    Returns the stages to append (and updates feet) or None."""
    cl = candidates(L, feet, P0, P1, P2, allow(L), allow_side=feet[L][0] != 'top')
    if not cl: return None
    fL = cl[0][1]
    added, new = [], list(feet)
    def rows_of(extra):
        rows = evaluate(plan + added + extra)
        n = len(plan) + len(added)
        return [rows[f'onto_top.{n + i + 1}'] for i in range(len(extra))]
    r0 = rows_of([word(L, fL)])[0]
    best_mu = r0.get('mu', 9)
    geo = lambda r: r['unreachable'] == 0 and r['past_stop'] == 0 and r['jump'] <= JUMP and r['clearance'] >= CLEAR and 'ALPHA AXIS' not in r.get('flags', '')
    if not geo(r0): return None
    log(f"  unlock leg {L + 1} ({word(L, fL)}: mu* {best_mu:.3f})")
    for rnd in range(rounds):
        improved = False
        for J in [0, 2, 4, 1, 3, 5]:
            if J == L: continue
            f3 = list(new); f3[L] = fL
            cj = candidates(J, f3, P0, P1, P2, allow(J), allow_side=new[J][0] != 'top', nclear=150, swing_feet=new)
            tried, pick = [], None
            for sc, f in cj:
                if len(tried) >= 8: break
                if any(g[0] == f[0] and abs(g[1] - f[1]) < 0.05 and abs(g[2] - f[2]) < (0.05 if f[0] == 'top' else 15) for g in tried): continue
                tried.append(f)
                rj, rl = rows_of([word(J, f), word(L, fL)])
                if clean(rj) and geo(rl) and rl.get('mu', 9) < best_mu - 1e-3 and (not pick or rl['mu'] < pick[0]):
                    pick = (rl['mu'], f, rj)
            if pick:
                best_mu = pick[0]; new[J] = pick[1]; added.append(word(J, pick[1])); improved = True
                log(f"[{len(plan) + len(added)}] {added[-1]:40s} {fmt(pick[2])}  (leg {L + 1} then needs mu* {best_mu:.3f})")
                if best_mu <= MU: break
        if best_mu <= MU or not improved: break
    if best_mu > MU: return None
    rl = rows_of([word(L, fL)])[0]
    new[L] = fL
    feet[:] = new
    added.append(word(L, fL))
    log(f"[{len(plan) + len(added)}] {added[-1]:40s} {fmt(rl)}")
    return added

def greedy(poses, start, feet, margin=0.12, eps=0.05, K=4, KMAX=16, top_from=-0.35, log=print, plan=None):
    plan, P0 = list(plan or []), start
    def allow(leg):
        return kin.SIDE[leg] > 0 and (feet[leg][0] == 'top' or kin.hip_world(leg, P0)[2] > top_from)
    def commit(leg, best):
        feet[leg] = best[1]
        plan.append(word(leg, best[1]))
        log(f"[{len(plan)}] {plan[-1]:40s} {fmt(best[2])}")
        checkpoint(plan)
    def make_room(leg, depth, reserved=()):
        # the leg whose foothold blocks this one's best candidates steps first (recursively, depth 2)
        for J in sorted(range(6), key=lambda j: math.dist(foot_point(j, feet[j]), foot_point(leg, feet[leg]))):
            if J == leg or J in reserved: continue
            f2 = list(feet); f2[J] = None
            cl = candidates(leg, f2, P0, P1, P2, allow(leg), allow_side=feet[leg][0] != 'top')
            if not cl: continue
            log(f"  {'  ' * depth}leg {leg + 1} blocked by leg {J + 1}: it steps first")
            f3 = list(feet); f3[leg] = cl[0][1]
            cj = candidates(J, f3, P0, P1, P2, allow(J), allow_side=feet[J][0] != 'top', nclear=200, swing_feet=feet)
            bj = try_steps(plan, J, cj, K, KMAX, log) if cj else None
            if not bj and depth < 1:
                saved = feet[leg]; feet[leg] = cl[0][1]
                bj = make_room(J, depth + 1, reserved + (leg,))
                feet[leg] = saved
                if bj:
                    # J stepped inside (committed); now J again is placed: done by the recursion
                    pass
            if not bj: continue
            if bj is not True: commit(J, bj)
            cands = candidates(leg, feet, P0, P1, P2, allow(leg), allow_side=feet[leg][0] != 'top')
            best = try_steps(plan, leg, cands, K, KMAX, log)
            if best:
                if depth > 0:
                    commit(leg, best)
                    return True
                return best
        return None
    for k in range(len(poses)):
        P1 = poses[k]
        P2 = poses[k + 1] if k + 1 < len(poses) else None
        FUTURE[:] = poses[k + 1:]
        for leg in ORDER:
            cur = score_foothold(leg, feet[leg], feet, P0, P1, P2)
            cands = candidates(leg, feet, P0, P1, P2, allow(leg), allow_side=feet[leg][0] != 'top')
            if cur and (not cands or cands[0][0] < cur[0] + eps) and cur[1] >= margin:
                continue
            best = try_steps(plan, leg, cands, K, KMAX, log)
            if not best and not (cur and cur[1] > 0.03):
                more = unlock(plan, feet, leg, P0, P1, P2, allow, log)
                if more:
                    plan += more
                    checkpoint(plan)
                    continue
                best = make_room(leg, 0)
            if best is True: continue
            if not best:
                if cur and cur[1] > 0.03:
                    p = foot_point(leg, feet[leg])
                    life = 0
                    for Pf in FUTURE[:LIFE_N]:
                        if kin.leg_margin(leg, Pf, p)[0] < 0.03 or kin.leg_clearance(leg, Pf, p, {})[0] < 0.0105: break
                        life += 1
                    if life <= UNLOCK_LIFE:
                        # its foothold will not last: free it now, while the others can still be arranged
                        more = unlock(plan, feet, leg, P0, P1, P2, allow, log)
                        if more:
                            plan += more
                            checkpoint(plan)
                            continue
                    log(f"  leg {leg + 1}: no clean new foothold at yaw {P0[3]}; it stays (margin {cur[1]:.3f}, life {life})")
                    continue
                log(f"  no clean foothold for leg {leg + 1} at yaw {P0[3]}")
                return plan, feet, P0, False
            commit(leg, best)
        plan.append(body_word(P1))
        r = evaluate(plan)[f'onto_top.{len(plan)}']
        log(f"[{len(plan)}] {plan[-1]:40s} {fmt(r)}")
        if clean(r): checkpoint(plan)
        if not clean(r):
            return plan, feet, P0, False
        P0 = P1
    return plan, feet, P0, True

START = (-0.315, -0.36, 0, 0)
FEET0 = [('side', -0.727, 6.7), ('side', -0.727, 6.7), ('side', -0.399, 0.0), ('side', -0.399, 0.0),
         ('side', -0.127, -5.6), ('side', -0.127, -5.6)]

def schedule(spec):
    """'0:-10:5,-10:-30:2.5,-30:-90:5' -> the yaws after the start, each with its share of the rise."""
    out = []
    for part in spec.split(','):
        a, b, st = (float(v) for v in part.split(':'))
        n = int(round(abs(b - a) / st))
        out += [a + (b - a) * i / n for i in range(1, n + 1)]
    return out

if __name__ == '__main__':
    psis = schedule(os.environ.get('SCHED', '0:-10:5,-10:-30:2.5,-30:-90:5'))
    Z0, Z1, X = float(os.environ.get('Z0', -0.36)), float(os.environ.get('Z1', -0.2)), float(os.environ.get('X', -0.315))
    if os.environ.get('H6'):
        # the body's height keeps leg 6's hip (front left, the first on the top) at H6 from the top
        h6 = float(os.environ['H6'])
        zlaw = lambda p: h6 - (0.3 * math.cos(math.radians(p)) - 0.18 * math.sin(math.radians(p)))
    else:
        zlaw = lambda p: Z0 + (Z1 - Z0) * p / -90.0
    poses = [(X, zlaw(p), 0, p) for p in psis]
    start, feet, prefix = START, list(FEET0), []
    if os.environ.get('RESUME'):
        # go on from a plan (e.g. a checkpoint): its feet and its last body pose
        prefix = [s.strip() for s in open(os.environ['RESUME']).read().replace('\n', ' ').split(';') if s.strip()]
        for st in prefix:
            w = st.split()
            if w[0] in ('side', 'top'): feet[int(w[1]) - 1] = (w[0], float(w[2]), float(w[3]))
            elif w[0] == 'body': start = (float(w[1]), float(w[2]), float(w[3]), float(w[5]))
        poses = [P for P in poses if P[3] < start[3] - 1e-9]
    plan, feet, P, ok = greedy(poses, start, feet, plan=prefix)
    print('evaluations', NEVAL, 'complete' if ok else 'stopped', 'at', P)
    print(';\n'.join(plan))
