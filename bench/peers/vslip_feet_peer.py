#!/usr/bin/python3
"""Python peer of Stride's V-SLIP with feet closed loop (Visser et al., "Bipedal locomotion using
variable stiffness actuation", Sec. IV, eqs. (11)-(14), Proposition 2; double support: the V-SLIP
with Proposition 1, eqs. (5), (9), (10)).

Same equations, same modes, guards and momentum maps as models/src/slip/vslip_feet.cpp, integrated
with scipy.integrate.solve_ivp and its event location. numpy/scipy only.

Input: a JSON file (or '-' for stdin) with
  {"params":    {hip_mass, rest_length, transition_margin, attack_angle, stiffness, stiffness_min,
                 stiffness_max, kappa_p, kappa_d, kappa_v, gravity, foot_mass, kappa_a, kappa_w},
   "reference": {"step_length": D, "single_support_time": T_swing,
                 "height": {"period", "mean", "cos": [...], "sin": [...]},
                 "speed":  {"period", "mean", "cos": [...], "sin": [...]}},
   "state":         [9 single-support entries, just after a lift-off]     (for --mode step)
   "section_state": [6 double-support entries, just before a lift-off]   (for --mode poincare)}
Missing params take Visser Table I values; the Fourier series are those of Stride's
ReferenceGait (s(x) = mean + sum_k cos_k cos(k w x) + sin_k sin(k w x), w = 2 pi / period).
Stride writes this file with `bench_vslip_feet --export-peer FILE` (bench/vslip_feet_peer_input.hpp,
nlohmann::json; extra keys with Stride's own results are ignored here).

Usage:
  vslip_feet_peer.py INPUT.json --mode step      [--repeat N] [--rtol 1e-8] [--atol 1e-10] [--method RK45]
  vslip_feet_peer.py INPUT.json --mode poincare  [...]
Output (stdout, JSON): {"mode", "state", "time", "events", "rhs_evaluations", "wall_time_per_call"
  (mean), "wall_time_median", "cpu_time_median" (thread CPU time), "repeat", "rtol", "atol", "method"}.
  step:     state = single-support state just after the next lift-off (9 entries), time = step time.
  poincare: state = double-support state just before the next lift-off (6 entries; the Poincare
            map on the lift-off section, Stride's PoincareMap with Section::event(
            "double_support_band", "lift_off")), time = return time.
"""

import argparse
import json
import math
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

TABLE_I = dict(hip_mass=15.0, rest_length=1.0, transition_margin=0.01,
               attack_angle=62.5 * math.pi / 180.0, stiffness=2000.0, stiffness_min=0.0,
               stiffness_max=10000.0, kappa_p=350.0, kappa_d=40.0, kappa_v=15.0, gravity=9.81,
               foot_mass=2.5, kappa_a=1000.0, kappa_w=40.0)


class Fourier:
    """s(x) = mean + sum_k (a_k cos(k w x) + b_k sin(k w x)) and its first two derivatives."""

    def __init__(self, d):
        self.w = 2.0 * math.pi / d["period"]
        self.mean = d["mean"]
        self.a = np.asarray(d["cos"], dtype=float)
        self.b = np.asarray(d["sin"], dtype=float)
        self.k = np.arange(1, len(self.a) + 1, dtype=float)
        self.kw = self.k * self.w

    def eval3(self, x):
        c = np.cos(self.kw * x)
        s = np.sin(self.kw * x)
        v = self.mean + float(self.a @ c + self.b @ s)
        d1 = float(self.kw @ (self.b * c - self.a * s))
        d2 = float(-(self.kw * self.kw) @ (self.a * c + self.b * s))
        return v, d1, d2


class Model:
    def __init__(self, params, reference):
        p = dict(TABLE_I)
        p.update(params or {})
        self.p = p
        self.height = Fourier(reference["height"])
        self.speed = Fourier(reference["speed"])
        self.step = reference["step_length"]
        self.tsw = reference["single_support_time"]
        self.m = p["hip_mass"] + p["foot_mass"]
        self.d = p["foot_mass"] * p["rest_length"] / self.m
        self.jc = p["hip_mass"] * self.d ** 2 + p["foot_mass"] * (p["rest_length"] - self.d) ** 2
        self.ulo = p["stiffness_min"] - p["stiffness"]
        self.uhi = p["stiffness_max"] - p["stiffness"]
        self.q3_end = math.pi - p["attack_angle"]
        self.nrhs = 0

    # ------------------------------------------------------------ references
    def min_jerk(self, start, tau):
        """Minimum-jerk q3*(tau) from start to pi - alpha0 over T_swing, held outside (Sec. IV-C)."""
        T = self.tsw
        end = self.q3_end
        if tau < 0.0:
            return start, 0.0, 0.0
        if tau >= T:
            return end, 0.0, 0.0
        s = tau / T
        dd = end - start
        return (start + dd * s ** 3 * (10 - 15 * s + 6 * s * s),
                dd * s * s * (30 - 60 * s + 30 * s * s) / T,
                dd * s * (60 - 180 * s + 120 * s * s) / (T * T))

    # ------------------------------------------------------------ single support, eq. (13)
    def ss_terms(self, x):
        p = self.p
        q1, q2, q3, p1, p2, p3, c = x[0], x[1], x[2], x[3], x[4], x[5], x[6]
        m, d, jc, l0, k0 = self.m, self.d, self.jc, p["rest_length"], p["stiffness"]
        s3, c3 = math.sin(q3), math.cos(q3)
        v1, v2, v3 = p1 / m, p2 / m, p3 / jc
        qd = (v1 - d * s3 * v3, v2 + d * c3 * v3, v3)            # q' = S^-1 M^-1 p
        rx, ry = q1 - c, q2
        l = math.hypot(rx, ry)
        dv = (k0 * (l - l0) * rx / l, m * p["gravity"] + k0 * (l - l0) * ry / l,
              -m * p["gravity"] * d * c3)                          # dV/dq
        # p' = -S^-T dV/dq (+ S^-T (D^T - D) S^-1 v = 0 here) + S^-T Bq u
        pd0 = (-dv[0], -dv[1], d * s3 * dv[0] - d * c3 * dv[1] - dv[2])
        b1 = ((l0 - l) * rx / l, (l0 - l) * ry / l)               # d phi1 / dq
        bu1 = (b1[0], b1[1], -d * s3 * b1[0] + d * c3 * b1[1])     # S^-T [b1; 0]
        bu2 = (0.0, 0.0, 1.0)                                      # S^-T [0; 0; 1]
        # q'' = (d S^-1/dt) v + S^-1 M^-1 p'
        sdv = (-d * c3 * qd[2] * v3, -d * s3 * qd[2] * v3, 0.0)

        def accel(f):
            w1, w2, w3 = f[0] / m, f[1] / m, f[2] / jc
            return (w1 - d * s3 * w3, w2 + d * c3 * w3, w3)

        a_pd = accel(pd0)
        a0 = (sdv[0] + a_pd[0], sdv[1] + a_pd[1], sdv[2] + a_pd[2])
        g1 = accel(bu1)
        g2 = accel(bu2)
        return qd, pd0, a0, g1, g2, bu1, bu2

    def ss_control(self, x, terms):
        p = self.p
        qd, _, a0, g1, g2, _, _ = terms
        h, hs, hc = self.height.eval3(x[0])
        h1 = h - x[1]
        lf_h1 = hs * qd[0] - qd[1]
        lf2_h1 = hc * qd[0] ** 2 + hs * a0[0] - a0[1]
        r, rd, rdd = self.min_jerk(x[8], x[7])
        h3 = r - x[2]
        lf_h3 = rd - qd[2]
        lf2_h3 = rdd - a0[2]
        a11, a12 = hs * g1[0] - g1[1], hs * g2[0] - g2[1]
        a21, a22 = -g1[2], -g2[2]
        v1 = lf2_h1 + p["kappa_d"] * lf_h1 + p["kappa_p"] * h1
        v2 = lf2_h3 + p["kappa_w"] * lf_h3 + p["kappa_a"] * h3
        det = a11 * a22 - a12 * a21
        u1 = -(a22 * v1 - a12 * v2) / det
        u2 = -(-a21 * v1 + a11 * v2) / det
        u1c = min(max(u1, self.ulo), self.uhi)
        if u1c != u1:
            u2 = (-v2 - a21 * u1c) / a22
            u1 = u1c
        return u1, u2

    def ss_rhs(self, t, x):
        self.nrhs += 1
        terms = self.ss_terms(x)
        qd, pd0, _, _, _, bu1, bu2 = terms
        u1, u2 = self.ss_control(x, terms)
        return [qd[0], qd[1], qd[2],
                pd0[0] + bu1[0] * u1 + bu2[0] * u2,
                pd0[1] + bu1[1] * u1 + bu2[1] * u2,
                pd0[2] + bu1[2] * u1 + bu2[2] * u2,
                0.0, 1.0, 0.0]

    # ------------------------------------------------------------ double support, eq. (5)
    def ds_rhs_band(self, t, x):
        return self.ds_rhs(x, True)

    def ds_rhs_deep(self, t, x):
        return self.ds_rhs(x, False)

    def ds_rhs(self, x, band):
        self.nrhs += 1
        p = self.p
        mh, l0, k0 = p["hip_mass"], p["rest_length"], p["stiffness"]
        q1, q2 = x[0], x[1]
        qd1, qd2 = x[2] / mh, x[3] / mh
        dvx, dvy = 0.0, mh * p["gravity"]
        b = []
        for c in (x[4], x[5]):
            rx, ry = q1 - c, q2
            l = math.hypot(rx, ry)
            dvx += k0 * (l - l0) * rx / l
            dvy += k0 * (l - l0) * ry / l
            b.append(((l0 - l) * rx / l, (l0 - l) * ry / l))
        a0x, a0y = -dvx / mh, -dvy / mh
        h, hs, hc = self.height.eval3(q1)
        h1 = h - q2
        lf_h1 = hs * qd1 - qd2
        lf2_h1 = hc * qd1 ** 2 + hs * a0x - a0y
        a11 = (hs * b[0][0] - b[0][1]) / mh
        a12 = (hs * b[1][0] - b[1][1]) / mh
        v1 = lf2_h1 + p["kappa_d"] * lf_h1 + p["kappa_p"] * h1
        if band:  # eq. (9), Euclidean pseudo-inverse
            n2 = a11 * a11 + a12 * a12
            u1, u2 = -a11 * v1 / n2, -a12 * v1 / n2
        else:     # eq. (10)
            sp, ss, _ = self.speed.eval3(q1)
            h2 = sp - qd1
            lf_h2 = ss * qd1 - a0x
            a21, a22 = -b[0][0] / mh, -b[1][0] / mh
            v2 = lf_h2 + p["kappa_v"] * h2
            det = a11 * a22 - a12 * a21
            u1 = -(a22 * v1 - a12 * v2) / det
            u2 = -(-a21 * v1 + a11 * v2) / det
        u1 = min(max(u1, self.ulo), self.uhi)
        u2 = min(max(u2, self.ulo), self.uhi)
        return [qd1, qd2, -dvx + b[0][0] * u1 + b[1][0] * u2, -dvy + b[0][1] * u1 + b[1][1] * u2,
                0.0, 0.0]

    # ------------------------------------------------------------ momentum maps (Sec. IV-B)
    def touchdown(self, x):
        mh = self.p["hip_mass"]
        qd, *_ = self.ss_terms(x)
        return np.array([x[0], x[1], mh * qd[0], mh * qd[1], x[6],
                         x[0] - self.p["rest_length"] * math.cos(x[2])])

    def lift_off(self, x):
        mh, l0 = self.p["hip_mass"], self.p["rest_length"]
        qd1, qd2 = x[2] / mh, x[3] / mh
        q3 = math.atan2(x[1], x[0] - x[4])
        s3, c3 = math.sin(q3), math.cos(q3)
        qd3 = -qd1 / (l0 * s3)
        return np.array([x[0] - self.step, x[1], q3, self.m * (qd1 + self.d * s3 * qd3),
                         self.m * (qd2 - self.d * c3 * qd3), self.jc * qd3, x[5] - self.step, 0.0, q3])

    # ------------------------------------------------------------ guards
    def ss_events(self):
        l0 = self.p["rest_length"]

        def touchdown(t, x):
            return x[1] - l0 * math.sin(max(x[2], math.pi / 2))
        touchdown.terminal, touchdown.direction = True, -1

        def flight(t, x):
            return math.hypot(x[0] - x[6], x[1]) - l0
        flight.terminal, flight.direction = True, 1

        def fall(t, x):
            return x[1] - 0.5 * l0
        fall.terminal, fall.direction = True, -1
        return [touchdown, flight, fall], ["touchdown", "flight", "fall"]

    def ds_events(self, band):
        l0, le = self.p["rest_length"], self.p["transition_margin"]

        def lmax(x):
            return max(math.hypot(x[0] - x[4], x[1]), math.hypot(x[0] - x[5], x[1]))

        def fall(t, x):
            return x[1] - 0.5 * l0
        fall.terminal, fall.direction = True, -1
        if band:
            def lift_off(t, x):
                return math.hypot(x[0] - x[4], x[1]) - l0
            lift_off.terminal, lift_off.direction = True, 1

            def deep(t, x):
                return (l0 - le) - lmax(x)
            deep.terminal, deep.direction = True, 1

            def front(t, x):
                return math.hypot(x[0] - x[5], x[1]) - l0
            front.terminal, front.direction = True, 1
            return [lift_off, deep, front, fall], ["lift_off", "deep", "front_lift_off", "fall"]

        def to_band(t, x):
            return lmax(x) - (l0 - le)
        to_band.terminal, to_band.direction = True, 1
        return [to_band, fall], ["band", "fall"]

    # ------------------------------------------------------------ simulation
    def run_until_lift_off(self, x, mode, t0, opts, max_time=10.0, max_events=100):
        """Integrates from (t0, x) in `mode` through the events until the next lift-off; returns
        (pre-lift-off double-support state, post-lift-off single-support state, time, events)."""
        t = t0
        events = 0
        while events < max_events:
            if mode == "single_support":
                fun, (evs, names) = self.ss_rhs, self.ss_events()
            else:
                band = mode == "double_support_band"
                fun = self.ds_rhs_band if band else self.ds_rhs_deep
                evs, names = self.ds_events(band)
            sol = solve_ivp(fun, (t, t0 + max_time), x, method=opts["method"], rtol=opts["rtol"],
                            atol=opts["atol"], events=evs)
            if sol.status != 1:
                raise RuntimeError("no event before %g s in mode %s (%s)" % (max_time, mode, sol.message))
            # the earliest event (ties: guard order, as Stride's priority/index rule)
            best = None
            for i, te in enumerate(sol.t_events):
                if len(te) and (best is None or te[0] < best[0]):
                    best = (te[0], i)
            te, i = best
            xe = sol.y_events[i][0]
            name = names[i]
            events += 1
            t = te
            if mode == "single_support":
                if name != "touchdown":
                    raise RuntimeError("failure guard '%s' at t = %g" % (name, t))
                x, mode = self.touchdown(xe), "double_support_band"
            elif name == "lift_off":
                return xe, self.lift_off(xe), t, events
            elif name == "deep":
                x, mode = xe, "double_support"
            elif name == "band":
                x, mode = xe, "double_support_band"
            else:
                raise RuntimeError("failure guard '%s' at t = %g" % (name, t))
        raise RuntimeError("event limit")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("input", help="JSON input file ('-' for stdin)")
    ap.add_argument("--mode", choices=["step", "poincare"], default="step")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--rtol", type=float, default=1e-8)
    ap.add_argument("--atol", type=float, default=1e-10)
    ap.add_argument("--method", default="RK45", help="solve_ivp method (RK45, DOP853, LSODA, BDF, ...)")
    args = ap.parse_args()
    data = json.load(sys.stdin if args.input == "-" else open(args.input))
    model = Model(data.get("params"), data["reference"])
    opts = dict(rtol=args.rtol, atol=args.atol, method=args.method)
    result = None
    t_start = time.perf_counter()
    calls, cpu = [], []
    for _ in range(max(1, args.repeat)):
        t_call = time.perf_counter()
        c_call = time.thread_time()
        model.nrhs = 0
        if args.mode == "step":
            x0 = np.asarray(data["state"], dtype=float)
            _, post, t, ev = model.run_until_lift_off(x0, "single_support", 0.0, opts)
            result = (post, t, ev)
        else:
            xs = np.asarray(data["section_state"], dtype=float)
            pre, _, t, ev = model.run_until_lift_off(model.lift_off(xs), "single_support", 0.0, opts)
            result = (pre, t, ev + 1)
        calls.append(time.perf_counter() - t_call)
        cpu.append(time.thread_time() - c_call)
    wall = (time.perf_counter() - t_start) / max(1, args.repeat)
    state, t, ev = result
    json.dump(dict(mode=args.mode, state=[float(v) for v in state], time=float(t), events=ev,
                   rhs_evaluations=model.nrhs, wall_time_per_call=wall,
                   wall_time_median=sorted(calls)[len(calls) // 2],
                   cpu_time_median=sorted(cpu)[len(cpu) // 2], repeat=max(1, args.repeat),
                   rtol=args.rtol, atol=args.atol, method=args.method), sys.stdout, indent=1)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
