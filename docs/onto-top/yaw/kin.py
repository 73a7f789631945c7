"""Leg kinematics of hexclimb (core/kinematics/leg.cpp) and the plan's body poses (core/stages/onto_top.cpp),
pure Python, for screening footholds before the real dry run.  Coordinates: the plan's, the pole axis at x = 0,
heights relative to the top."""
from math import sin, cos, atan2, acos, hypot, radians, degrees, sqrt

A, B, C, L1, L2, HIP_OFF, RHO, R_POLE = 0.6, 0.3, 0.06, 0.3, 0.198, 0.03, 0.015, 0.24
RF = R_POLE + RHO
ALPHA_MAX, BETA_MAX, GAMMA_MIN, GAMMA_MAX = 1.4, 1.8, -0.2, 3.0
ALLOW_UNDER = False
SIDE = [-1, 1, -1, 1, -1, 1]  # index 0..5 = legs 1..6; even legs on the left
HIP = [([-A / 2, 0.0, A / 2][i // 2], SIDE[i] * (B / 2 + HIP_OFF), 0.0) for i in range(6)]

def mat_mul(P, Q):
    return [[sum(P[i][k] * Q[k][j] for k in range(3)) for j in range(3)] for i in range(3)]

def mv(M, v):
    return tuple(sum(M[i][k] * v[k] for k in range(3)) for i in range(3))

def mtv(M, v):
    return tuple(sum(M[k][i] * v[k] for k in range(3)) for i in range(3))

def body_R(tau_deg, yaw_deg):
    t = -(3.141592653589793 / 2 - radians(tau_deg))
    Ry = [[cos(t), 0, sin(t)], [0, 1, 0], [-sin(t), 0, cos(t)]]
    p = radians(yaw_deg)
    Rz = [[cos(p), -sin(p), 0], [sin(p), cos(p), 0], [0, 0, 1]]
    return mat_mul(Ry, Rz)

def sub(a, b): return tuple(x - y for x, y in zip(a, b))
def add(a, b): return tuple(x + y for x, y in zip(a, b))

def ik(leg, rel):
    s = SIDE[leg]
    hx, hy = rel[0], s * rel[1]
    horiz = hypot(hx, hy)
    under = hy < 0
    if not under:
        alpha, rho = atan2(hx, hy), horiz
    else:
        alpha, rho = atan2(-hx, -hy), -horiz
    z = rel[2]
    d = hypot(rho, z)
    dd = min(max(d, abs(L1 - L2)), L1 + L2)
    cg = max(-1.0, min(1.0, (dd * dd - L1 * L1 - L2 * L2) / (2 * L1 * L2)))
    gamma = acos(cg)
    psi = atan2(L2 * sin(gamma), L1 + L2 * cos(gamma))
    beta = atan2(z, rho) + psi
    return alpha, beta, gamma, d, under

def leg_margin(leg, body, foot):
    """body = (X, Z, tau_deg, yaw_deg); foot in plan coordinates.  The smallest joint margin [rad]
    (reach margin x3 [m]); negative: unreachable, past a stop, or the foot under the body."""
    X, Z, tau, yaw = body[:4]
    R = body_R(tau, yaw)
    rel = sub(mtv(R, sub(foot, centre(body))), HIP[leg])
    a, b, g, d, under = ik(leg, rel)
    m = min(ALPHA_MAX - abs(a), BETA_MAX - abs(b), g - GAMMA_MIN, GAMMA_MAX - g, 3 * (L1 + L2 - d), 3 * (d - abs(L1 - L2)))
    # A foot under the body (inboard of its hip) is reachable from an outboard one only through the
    # hip's own normal line (alpha flips by 180 deg elsewhere): treated as out of bounds.
    if under and not ALLOW_UNDER: m = min(m, -0.5)
    return m, (degrees(a), degrees(b), degrees(g), d, under)

def centre(body):
    """body = (X, Z, tau_deg, yaw_deg[, Y]): the centre X ahead of the axis, Y lateral, Z above the top."""
    return (body[0], body[4] if len(body) > 4 else 0.0, body[1])

def hip_world(leg, body):
    return add(mv(body_R(body[2], body[3]), HIP[leg]), centre(body))

def side_point(leg, z, polar_deg):
    p = radians(polar_deg)
    return (-RF * sin(p), SIDE[leg] * RF * cos(p), z)

def top_point(leg, x, y):
    return (x, SIDE[leg] * y, RHO)

def polar_of(leg, y):
    """polar [deg] of the near-side point at world lateral y."""
    return degrees(acos(max(-1.0, min(1.0, SIDE[leg] * y / RF))))

# --- links and clearances (core/physics/collision.cpp, approximately: sampled) ---
THIGH_R, SHANK_R, FOOT_LEN, HIP_R = 0.025, 0.008, 0.02, 0.03
HALF = (A / 2, B / 2, C / 2)

def leg_points(leg, body, foot):
    """(hip, knee, shank end) in plan coordinates, or None if the IK fails."""
    R = body_R(body[2], body[3])
    bp = centre(body)
    rel = sub(mtv(R, sub(foot, bp)), HIP[leg])
    a, b, g, d, under = ik(leg, rel)
    s = SIDE[leg]
    w = (sin(a), s * cos(a), 0.0)
    knee_b = tuple(HIP[leg][i] + L1 * (cos(b) * w[i] + (sin(b) if i == 2 else 0.0)) for i in range(3))
    hip = add(mv(R, HIP[leg]), bp)
    knee = add(mv(R, knee_b), bp)
    sh = sub(foot, knee)
    n = sqrt(sum(v * v for v in sh))
    keep = (n - FOOT_LEN) / n if n > FOOT_LEN else 0.0
    return hip, knee, tuple(knee[i] + keep * sh[i] for i in range(3))

def pole_distance(p):
    rad = hypot(p[0], p[1])
    if p[2] <= 0:
        if rad >= R_POLE: return rad - R_POLE
        return -min(R_POLE - rad, -p[2])
    if rad <= R_POLE: return p[2]
    return hypot(rad - R_POLE, p[2])

def box_distance(body, p):
    q = mtv(body_R(body[2], body[3]), sub(p, centre(body)))
    d = [abs(q[i]) - HALF[i] for i in range(3)]
    out = sqrt(sum(max(v, 0.0) ** 2 for v in d))
    return out + min(max(d), 0.0)

def seg_seg(p0, p1, q0, q1):
    d1, d2, r = sub(p1, p0), sub(q1, q0), sub(p0, q0)
    dot = lambda u, v: u[0] * v[0] + u[1] * v[1] + u[2] * v[2]
    a, e, f = dot(d1, d1), dot(d2, d2), dot(d2, r)
    c, bb = dot(d1, r), dot(d1, d2)
    den = a * e - bb * bb
    s = min(max((bb * f - c * e) / den, 0.0), 1.0) if den > 1e-18 else 0.0
    t = (bb * s + f) / e
    if t < 0: t, s = 0.0, min(max(-c / a, 0.0), 1.0)
    elif t > 1: t, s = 1.0, min(max((bb - c) / a, 0.0), 1.0)
    u = tuple(p0[i] + s * d1[i] - q0[i] - t * d2[i] for i in range(3))
    return sqrt(dot(u, u))

def caps_of(leg, body, foot):
    h, k, f = leg_points(leg, body, foot)
    return [(h, k, THIGH_R, 'thigh'), (k, f, SHANK_R, 'shank')]

def seg_min(fn, a, b, n=8):
    return min(fn(tuple(a[i] + (b[i] - a[i]) * j / n for i in range(3))) for j in range(n + 1))

def leg_clearance(leg, body, foot, others):
    """Smallest clearance [m] of `leg` (foot at `foot`) against the pole, the body and the legs in
    `others` = {leg: foot}, and what it is."""
    best = (9.0, '')
    caps = caps_of(leg, body, foot)
    for j, (a, b, r, name) in enumerate(caps):
        d = seg_min(pole_distance, a, b) - r
        if d < best[0]: best = (d, f'leg {leg + 1} {name} - pole')
        aa = a
        if j == 0:
            L = sqrt(sum((b[i] - a[i]) ** 2 for i in range(3)))
            sk = HIP_R + THIGH_R
            if L <= sk: continue
            aa = tuple(a[i] + (b[i] - a[i]) * sk / L for i in range(3))
        d = seg_min(lambda p: box_distance(body, p), aa, b) - r
        if d < best[0]: best = (d, f'leg {leg + 1} {name} - body')
    for o, fo in others.items():
        if o == leg: continue
        for a, b, r, name in caps:
            for c, e, r2, n2 in caps_of(o, body, fo):
                d = seg_seg(a, b, c, e) - r - r2
                if d < best[0]: best = (d, f'leg {leg + 1} {name} - leg {o + 1} {n2}')
    return best
