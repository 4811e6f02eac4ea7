#!/usr/bin/python3
"""scipy peer of one closed-loop step of the 5-link walker (Stride bench_hzd).

Usage: /usr/bin/python3 bench/peers/walker_peer.py PEER.json [--repeats N]

PEER.json comes from `bench_hzd --export-peer PEER.json`: the planar tree (bodies: parent,
mass, com_axial, com_normal, inertia, length), the controller (output map q_J = S q + s0,
θ = c q + θ0, Bézier coefficients, θ±, PD gains), tolerances, the start state and Stride's
result of the same step. This script integrates the same closed loop with
scipy.integrate.solve_ivp (DOP853, the same rtol/atol) from the start state to the impact
event (swing-foot height crossing zero downward), compares the pre-impact state and the event
time with Stride's, and prints one JSON line with its wall time per step (median of N).

The equations are written here independently of Stride's C++ (same physics, other code):
  - kinematics in absolute angles φ = T q (T: ancestor-or-self matrix of the tree);
  - M(φ) = Σ m_i J_iᵀ J_i + Σ I_i e_i e_iᵀ with J_i the Jacobian of the centre of mass of body i;
  - Coriolis/centrifugal force c_φ = Σ m_i J_iᵀ (J̇_i φ̇) from the centripetal accelerations
    J̇_i φ̇ = −Σ_k ℓ_k φ̇_k² e(φ_k) − d_i φ̇_i² e(φ_i) − n_i φ̇_i² ν(φ_i) (Kane's form);
  - gravity G = −Σ m_i J_iᵀ g; in q: M_q = Tᵀ M T, c_q = Tᵀ c_φ, G_q = Tᵀ G;
  - input-output linearization onto y = h_r(θ) − q_J with ÿ = −K_P y − K_D ẏ (Bauer2016
    eqs. (44)-(47)), torques entering as Sᵀ u.
"""

import json
import math
import sys
import time

try:
    import numpy as np
    from scipy.integrate import solve_ivp
except ImportError as e:  # pragma: no cover
    print(f"walker_peer.py: {e}", file=sys.stderr)
    sys.exit(3)


class Walker:
    def __init__(self, d):
        self.bodies = d["bodies"]
        self.n = len(self.bodies)
        n = self.n
        self.T = np.zeros((n, n))
        for i in range(n):
            j = i
            while j >= 0:
                self.T[i, j] = 1.0
                j = self.bodies[j]["parent"]
        self.ancestors = []  # proper ancestors of each body, root first
        for i in range(n):
            chain, j = [], self.bodies[i]["parent"]
            while j >= 0:
                chain.append(j)
                j = self.bodies[j]["parent"]
            self.ancestors.append(chain[::-1])
        self.m = np.array([b["mass"] for b in self.bodies])
        self.inertia = np.array([b["inertia"] for b in self.bodies])
        self.length = np.array([b["length"] for b in self.bodies])
        self.ca = np.array([b["com_axial"] for b in self.bodies])
        self.cn = np.array([b["com_normal"] for b in self.bodies])
        self.g = np.array([0.0, -d["gravity"]])
        self.foot = d["swing_foot_body"]
        self.S = np.array(d["selection"])
        self.s0 = np.array(d["offset"])
        self.c = np.array(d["phase_row"])
        self.c0 = d["phase_offset"]
        self.alpha = np.array(d["alpha"])
        self.tp, self.tm = d["theta_plus"], d["theta_minus"]
        self.kp, self.kd = d["kp"], d["kd"]
        self.M = self.alpha.shape[1] - 1
        deg = self.M
        self.binom = np.array([math.comb(deg, j) for j in range(deg + 1)], dtype=float)
        self.d1 = deg * (self.alpha[:, 1:] - self.alpha[:, :-1])
        self.d2 = (deg - 1) * (self.d1[:, 1:] - self.d1[:, :-1]) if deg >= 2 else np.zeros((self.alpha.shape[0], 1))

    @staticmethod
    def bernstein(deg, s):
        k = np.arange(deg + 1)
        return np.array([math.comb(deg, j) for j in k]) * s ** k * (1.0 - s) ** (deg - k)

    def reference(self, theta):
        ds = 1.0 / (self.tm - self.tp)
        s = (theta - self.tp) * ds
        h = self.alpha @ self.bernstein(self.M, s)
        dh = self.d1 @ self.bernstein(self.M - 1, s) * ds
        ddh = self.d2 @ self.bernstein(self.M - 2, s) * ds * ds
        return h, dh, ddh

    def dynamics(self, q, qd):
        phi = self.T @ q
        phid = self.T @ qd
        n = self.n
        e = np.stack([np.cos(phi), np.sin(phi)], axis=1)      # body axes
        nu = np.stack([-np.sin(phi), np.cos(phi)], axis=1)    # body normals
        Mphi = np.diag(self.inertia).astype(float)
        cphi = np.zeros(n)
        Gphi = np.zeros(n)
        for i in range(n):
            J = np.zeros((2, n))
            acc = np.zeros(2)
            for k in self.ancestors[i]:
                J[:, k] += self.length[k] * nu[k]
                acc -= self.length[k] * phid[k] ** 2 * e[k]
            J[:, i] += self.ca[i] * nu[i] - self.cn[i] * e[i]
            acc -= self.ca[i] * phid[i] ** 2 * e[i] + self.cn[i] * phid[i] ** 2 * nu[i]
            Mphi += self.m[i] * J.T @ J
            cphi += self.m[i] * J.T @ acc
            Gphi -= self.m[i] * J.T @ self.g
        T = self.T
        return T.T @ Mphi @ T, T.T @ cphi, T.T @ Gphi

    def rhs(self, t, x):
        n = self.n
        q, qd = x[:n], x[n:]
        Mq, c, G = self.dynamics(q, qd)
        theta = self.c @ q + self.c0
        h, dh, ddh = self.reference(theta)
        Phi = np.outer(dh, self.c) - self.S
        y = h - (self.S @ q + self.s0)
        yd = Phi @ qd
        B = self.S.T
        Minv_B = np.linalg.solve(Mq, B)
        drift = -np.linalg.solve(Mq, c + G)
        A = Phi @ Minv_B
        thd = self.c @ qd
        rhs = -self.kp * y - self.kd * yd - Phi @ drift - ddh * thd * thd
        u = np.linalg.solve(A, rhs)
        return np.concatenate([qd, drift + Minv_B @ u])

    def swing_foot_height(self, t, x):
        q = x[: self.n]
        phi = self.T @ q
        chain = self.ancestors[self.foot] + [self.foot]
        return sum(self.length[k] * math.sin(phi[k]) for k in chain)


def main(argv):
    if len(argv) < 2:
        print(__doc__, file=sys.stderr)
        return 1
    repeats = 5
    if "--repeats" in argv:
        repeats = max(1, int(argv[argv.index("--repeats") + 1]))
    with open(argv[1]) as f:
        d = json.load(f)
    w = Walker(d)
    x0 = np.array(d["x0"])
    def event(t, x):
        return w.swing_foot_height(t, x)

    event.terminal = True
    event.direction = -1.0
    times, sol = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        # The foot starts on the ground and rises: a falling-only event is not taken at t = 0.
        sol = solve_ivp(w.rhs, (0.0, 3.0), x0, method="DOP853", rtol=d["rtol"], atol=d["atol"],
                        events=event, first_step=None)
        times.append(time.perf_counter() - start)
    times.sort()
    te = sol.t_events[0]
    ok = len(te) > 0
    t_event = float(te[0]) if ok else float("nan")
    x_event = sol.y_events[0][0] if ok else np.full(2 * w.n, np.nan)
    ref = np.array(d["stride_state_before"])
    diff = float(np.max(np.abs(x_event - ref))) if ok else float("nan")
    out = {
        "peer": "scipy.integrate.solve_ivp DOP853",
        "seconds_per_step": times[len(times) // 2],
        "repeats": repeats,
        "rhs_evaluations": int(sol.nfev),
        "event_time": t_event,
        "stride_event_time": d["stride_event_time"],
        "event_time_difference": abs(t_event - d["stride_event_time"]) if ok else None,
        "max_state_difference": diff,
        "stride_seconds_per_step": d["stride_seconds_per_step"],
        "ratio_peer_over_stride": times[len(times) // 2] / d["stride_seconds_per_step"],
        "stride_adams_seconds_per_step": d.get("stride_adams_seconds_per_step"),
        "ratio_peer_over_stride_adams": times[len(times) // 2] / d["stride_adams_seconds_per_step"]
        if d.get("stride_adams_seconds_per_step") else None,
    }
    print(json.dumps(out))
    return 0 if ok else 2


if __name__ == "__main__":
    sys.exit(main(sys.argv))
