#!/usr/bin/env python3
"""Cross-check of the statics (SPEC §9) against an independent formulation.

Reads the stances written by hexclimb-statics-export and recomputes μ* with
scipy.optimize.linprog (HiGHS), from nothing but the exported forward
kinematics values:

* Jacobians by central finite differences of the exported FK values (the
  contact point moves rigidly with the shank: tip(q) + R_shank(q) R_shank(q0)ᵀ (c0 − tip0));
* gravity torques from the link centres those values give (the mass model of
  the multibody: body box at the body centre, hip housings at the attachments,
  thighs at hip–knee midpoints, shanks at knee–tip midpoints);
* the friction pyramid in face form (3 free force components per foot and
  K face inequalities), where the C++ side uses the edge (generator) form;
* μ* = least feasible point of the same 1e-4 lattice, by this script's own bisection.

μ* must agree within 1e-3 for every stance (∞ with ∞), and at least 30 of the
stances must be finite.

  statics_crosscheck.py STANCES.json
"""
import json
import math
import sys

import numpy as np
from scipy.optimize import linprog

TOL = 1e-3


def pyramid_basis(n):
    t1 = np.array([1.0, 0, 0]) - n[0] * n
    if np.linalg.norm(t1) < 1e-6:
        t1 = np.array([0, 1.0, 0]) - n[1] * n
    t1 /= np.linalg.norm(t1)
    return t1, np.cross(n, t1)


def skew(r):
    return np.array([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])


class Stance:
    def __init__(self, doc, s):
        rb = doc["robot"]
        self.K = doc["pyramid_sides"]
        self.h = doc["fd_step"]
        self.g = np.array(doc["gravity"])
        p = np.array(s["body_p"])
        R = np.array(s["body_R"])
        attach = [np.array(a) for a in rb["attach"]]
        m_box = rb["body_mass"] - 6 * rb["hip_mass"]
        self.mass = rb["total_mass"]
        U = s["u_max"]

        def world(leg, v):
            return p + R @ (attach[leg] + np.asarray(v))

        com = m_box * p
        self.contacts = []  # (point, normal, leg)
        self.joint_rows = []  # (contact index or -1, a (3) world, g, U, name)
        for leg, L in enumerate(s["legs"]):
            fk = L["fk"]
            f0 = fk[0]
            tip0, knee0 = np.array(f0["tip"]), np.array(f0["knee"])
            Rs0 = np.array(f0["R_shank"])
            com = com + rb["hip_mass"] * world(leg, [0, 0, 0])
            com = com + rb["thigh_mass"] * world(leg, knee0 / 2)
            com = com + rb["shank_mass"] * world(leg, (knee0 + tip0) / 2)
            standing = L["standing"]
            contact_b = None
            if standing:
                c = np.array(L["contact"])
                contact_b = R.T @ (c - p) - attach[leg]  # relative to the attachment, body frame
                offset0 = Rs0.T @ (contact_b - tip0)      # in the shank's frame

            def potential(e):  # −Σ m g·p of the leg's links (body frame positions suffice for derivatives)
                tip, knee = np.array(e["tip"]), np.array(e["knee"])
                gb = R.T @ self.g
                return -(rb["thigh_mass"] * gb @ (knee / 2) + rb["shank_mass"] * gb @ ((knee + tip) / 2))

            def contact_point(e):
                return np.array(e["tip"]) + np.array(e["R_shank"]) @ offset0

            ci = -1
            if standing:
                ci = len(self.contacts)
                self.contacts.append((np.array(L["contact"]), np.array(L["normal"]) / np.linalg.norm(L["normal"]), leg))
            for k in range(3):
                plus, minus = fk[1 + 2 * k], fk[2 + 2 * k]
                g_k = (potential(plus) - potential(minus)) / (2 * self.h)  # drive torque holding the links
                a = np.zeros(3)
                if standing:
                    a = R @ ((contact_point(plus) - contact_point(minus)) / (2 * self.h))
                self.joint_rows.append((ci, a, g_k, U[3 * leg + k], "leg %d %s" % (leg + 1, "abg"[k])))
        self.com = com / self.mass

    def feasible(self, mu):
        """Face form: x = (f_1, …, f_n) free; mu = inf: half-spaces n·f ≥ 0 only."""
        n = len(self.contacts)
        if n == 0:
            return False
        for ci, a, g, U, name in self.joint_rows:
            if ci < 0 and abs(g) > U:
                return False
        A_eq = np.zeros((6, 3 * n))
        b_eq = np.zeros(6)
        b_eq[:3] = -self.mass * self.g
        rows, rhs = [], []
        cK = math.cos(math.pi / self.K)
        for i, (pt, nrm, leg) in enumerate(self.contacts):
            A_eq[:3, 3 * i:3 * i + 3] = np.eye(3)
            A_eq[3:, 3 * i:3 * i + 3] = skew(pt - self.com)
            r = np.zeros(3 * n)
            r[3 * i:3 * i + 3] = -nrm
            rows.append(r)
            rhs.append(0.0)
            if math.isfinite(mu):
                t1, t2 = pyramid_basis(nrm)
                for k in range(self.K):
                    ph = 2 * math.pi * (k + 0.5) / self.K
                    d = math.cos(ph) * t1 + math.sin(ph) * t2
                    r = np.zeros(3 * n)
                    r[3 * i:3 * i + 3] = d - mu * cK * nrm
                    rows.append(r)
                    rhs.append(0.0)
        for ci, a, g, U, name in self.joint_rows:
            if ci < 0:
                continue
            r = np.zeros(3 * n)
            r[3 * ci:3 * ci + 3] = a  # τ = g − a·f  ∈ [−U, U]
            rows.append(r)
            rhs.append(g + U)
            rows.append(-r)
            rhs.append(U - g)
        res = linprog(np.zeros(3 * n), A_ub=np.array(rows), b_ub=np.array(rhs), A_eq=A_eq, b_eq=b_eq,
                      bounds=[(None, None)] * (3 * n), method="highs")
        if res.status not in (0, 2):
            raise RuntimeError("linprog status %d: %s" % (res.status, res.message))
        return res.status == 0

    def least_friction(self, step, mu_max):
        if not self.feasible(math.inf):
            return math.inf
        if self.feasible(0.0):
            return 0.0
        lo, hi = 0, int(round(mu_max / step))
        if not self.feasible(hi * step):
            return math.inf
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if self.feasible(mid * step):
                hi = mid
            else:
                lo = mid
        return hi * step


def main():
    doc = json.load(open(sys.argv[1]))
    bad, finite = [], 0
    for idx, s in enumerate(doc["stances"]):
        st = Stance(doc, s)
        mu_py = st.least_friction(doc["friction_step"], doc["friction_max"])
        mu_cpp = math.inf if s["cpp_mu"] is None else s["cpp_mu"]
        agree = (math.isinf(mu_py) and math.isinf(mu_cpp)) or abs(mu_py - mu_cpp) <= TOL
        finite += math.isfinite(mu_cpp)
        print("%2d %-6s feet %d  C++ %-10s scipy %-10s %s %s" % (
            idx, s["kind"], len(st.contacts), mu_cpp, mu_py, "ok " if agree else "BAD", s["cpp_reason"]))
        if not agree:
            bad.append(idx)
    print("%d stances, %d finite, %d disagree" % (len(doc["stances"]), finite, len(bad)))
    if bad or finite < 30 or len(doc["stances"]) < 50:
        sys.exit(1)


if __name__ == "__main__":
    main()
