import kin, sys, yaw_search as ys
# per leg: best (joint margin, clearance vs pole/body only) foothold over the body path psi_a -> psi_b
def scan(leg, P0, P1, top=False):
    best = None
    grid = [('side', zi / 100, float(p)) for zi in range(-90, -2, 2) for p in range(-40, 181, 5)]
    if top: grid += [('top', xi / 100, yi / 100) for xi in range(-20, 21, 2) for yi in range(-20, 21, 2) if xi*xi+yi*yi <= 400]
    for f in grid:
        pt = ys.foot_point(leg, f)
        if kin.leg_margin(leg, P0, pt)[0] < 0.03: continue
        m1 = ys.path_margin(leg, f, P0, P1, n=4)
        if m1 < 0.03: continue
        c = min(kin.leg_clearance(leg, tuple(a + (b - a) * l for a, b in zip(P0, P1)), pt, {})[0] for l in (0, 0.5, 1))
        s = min(m1 / 0.2, c / 0.015)
        if not best or s > best[0]: best = (s, round(m1, 3), round(c * 1000, 1), f)
    return best
X = float(sys.argv[1]); Z0 = float(sys.argv[2]); Z1 = float(sys.argv[3]); step = float(sys.argv[4]); legs = [int(c) - 1 for c in sys.argv[5]]
n = int(round(90 / step))
for i in range(n):
    pa, pb = -step * i, -step * (i + 1)
    P0 = (X, Z0 + (Z1 - Z0) * i / n, 0, pa); P1 = (X, Z0 + (Z1 - Z0) * (i + 1) / n, 0, pb)
    print(pa, pb, ' | '.join(f'L{l+1} {scan(l, P0, P1, top=kin.SIDE[l] > 0)}' for l in legs))
