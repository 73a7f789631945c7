import kin, sys, yaw_search as ys
# per yaw: the best clearance (joint margin >= 0.05, outboard) of legs 2 and 5 on the side, body at lateral Y
X, Y = float(sys.argv[1]), float(sys.argv[2])
for psi in [-2.5 * i for i in range(0, 15)]:
    P = (X, -0.33, 0, psi, Y)
    out = []
    for leg in (1, 4):
        best = (-9, None)
        for zi in range(-80, -2, 2):
            for p in range(-20, 90, 5):
                f = ('side', zi / 100, float(p))
                pt = ys.foot_point(leg, f)
                m, q = kin.leg_margin(leg, P, pt)
                if m < 0.05: continue
                c = kin.leg_clearance(leg, P, pt, {})[0]
                if c > best[0]: best = (c, f, round(q[0]))
        out.append(f"L{leg+1} {best[0]*1000:.1f} {best[1]} a={best[2]}")
    print(psi, ' | '.join(out))
