#!/usr/bin/python3
"""Independent scipy peer of one closed-loop step of RABBIT with ankle springs (Farrell et al.).

Usage:
  /usr/bin/python3 scripts/rabbit_peer.py INPUT.json OUTPUT.json
  /usr/bin/python3 scripts/rabbit_peer.py --write-example INPUT.json   (a hand-made test input)

INPUT: {"model": {femur/tibia/torso _length, _mass, _inertia, _com [m, kg, kg m^2, m from the
hip/knee/hip], "gravity", "stiffness" K [N m/rad], "offset" q0 [rad]}, "reference": 5x5 a[j][k],
"law": {"kind": "finite_time", "epsilon": [5], "alpha": [5]} or {"kind": "pd", "kp": [5],
"kd": [5]}, "x0": [12], "rtol", "atol", "t_max" [s], "repeat": N, optional "method" (DOP853
default, LSODA, Radau)}. OUTPUT: {"t_impact" [s], "x_minus": [12], "x_plus": [12],
"rhs_evaluations", "steps" (accepted solver steps, the last one cut at the event), of one run;
"seconds_per_step": mean process CPU time of integration + reset over the N runs; "method"}.
Exit status 1 with one line "rabbit_peer.py: what: expected X, got Y" on bad input or no impact.

Paper: K. D. Farrell, C. Chevallereau, E. R. Westervelt, "Energetic effects of adding springs at
the passive ankles of a walking biped robot" (Secs. II-III). The dynamics are derived here from
the paper's description, independently of Stride's C++:

Coordinates q = (q1 stance hip, q2 stance knee, q3 swing hip, q4 swing knee, q5 torso), all
clockwise-positive; a segment at clockwise angle psi from the upward vertical points along
e(psi) = (sin psi, cos psi). The absolute segment angles are phi = T q:
  phi0 stance tibia (knee -> ankle) = q1 + q2 + q5      phi1 stance femur (hip -> knee) = q1 + q5
  phi2 torso (hip -> head)          = q5                phi3 swing femur  (hip -> knee) = q3 + q5
  phi4 swing tibia (knee -> ankle)  = q3 + q4 + q5.
With the stance ankle A at the origin every point is p = sum_k C_k e(phi_k) (rows of C below), so
(Lagrange with body-point Jacobians J_i = dp_i/dphi, columns C_ik e'(phi_k), e' = (cos, -sin)):
  M_phi = sum_i m_i J_i^T J_i + diag(I) = A o cos(phi_k - phi_l) + diag(I),  A = C^T diag(m) C,
  c_phi = sum_i m_i J_i^T Jdot_i phidot,  (c_phi)_k = sum_l A_kl sin(phi_k - phi_l) phidot_l^2,
  G_phi = dV/dphi = -g (m^T C) o sin(phi),  V = g sum_i m_i z_i,
  D = T^T M_phi T,  h = T^T (c_phi + G_phi),  h_k = K (q_a - q0) [1 1 0 0 1]^T   (eqs. (1)-(2)).
Controller (eqs. (13)-(17)): x = [q, qdot, s, sdot]; y = q - q^d(s), ydot = qdot - q^d' sdot;
v = q^d'' sdot^2 + psi; sddot = (-d5 v - L)/(d5 q^d'), L = h_5 + h_k,5; qddot = q^d' sddot + v.
psi is Bhat & Bernstein's finite-time law psi_i = Psi(y_i, eps_i ydot_i)/eps_i^2 or a PD law.
Event: swing-ankle height crosses 0 downwards with s > 0.5. Reset (eqs. (9)-(11)): plastic
impact of the swing ankle on the floating base [x_A, z_A, q] (KKT with its 2x7 Jacobian), then
the leg swap E, s+ = 0, sdot+ = d5(q+) qdot+ / (d5(q+) q^d'(0)).
"""

import json
import math
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

MODEL_KEYS = ("femur_length", "tibia_length", "torso_length", "femur_mass", "tibia_mass", "torso_mass",
              "femur_inertia", "tibia_inertia", "torso_inertia", "femur_com", "tibia_com", "torso_com",
              "gravity", "stiffness", "offset")
METHODS = ("DOP853", "LSODA", "Radau")

# phi = T q (rows: stance tibia, stance femur, torso, swing femur, swing tibia).
T = np.array([[1.0, 1, 0, 0, 1], [1, 0, 0, 0, 1], [0, 0, 0, 0, 1], [0, 0, 1, 0, 1], [0, 0, 1, 1, 1]])
E = np.array([[0.0, 0, 1, 0, 0], [0, 0, 0, 1, 0], [1, 0, 0, 0, 0], [0, 1, 0, 0, 0], [0, 0, 0, 0, 1]])
SPRING_ROW = T[0].copy()  # dq_a/dq = [1 1 0 0 1]


def _fail(what, expected, got):
    raise ValueError(f"{what}: expected {expected}, got {got}")


def _vector(d, key, n, what):
    v = d.get(key)
    if not isinstance(v, list) or len(v) != n:
        _fail(f"{what} '{key}'", f"a list of {n} numbers", v)
    v = np.asarray(v, dtype=float)
    if not np.all(np.isfinite(v)):
        _fail(f"{what} '{key}'", "finite numbers", v.tolist())
    return v


class Rabbit:
    """RABBIT with massless feet and a linear stance-ankle spring (Farrell eqs. (1)-(11))."""

    def __init__(self, model):
        for k in MODEL_KEYS:
            if not isinstance(model.get(k), (int, float)) or not math.isfinite(model[k]):
                _fail(f"model '{k}'", "a finite number", model.get(k))
        for k in MODEL_KEYS[:12]:
            if model[k] <= 0:
                _fail(f"model '{k}'", "> 0", model[k])
        if model["gravity"] < 0 or model["stiffness"] < 0:
            _fail("model 'gravity'/'stiffness'", ">= 0", (model["gravity"], model["stiffness"]))
        lf, lt, lT = model["femur_length"], model["tibia_length"], model["torso_length"]
        cf, ct, cT = model["femur_com"], model["tibia_com"], model["torso_com"]
        self.g, self.K, self.q0 = model["gravity"], model["stiffness"], model["offset"]
        # Bodies (rows): stance tibia, stance femur, torso, swing femur, swing tibia.
        self.masses = np.array([model["tibia_mass"], model["femur_mass"], model["torso_mass"],
                                model["femur_mass"], model["tibia_mass"]])
        self.inertias = np.array([model["tibia_inertia"], model["femur_inertia"], model["torso_inertia"],
                                  model["femur_inertia"], model["tibia_inertia"]])
        self.m = float(self.masses.sum())
        self.C = np.array([[-(lt - ct), 0, 0, 0, 0],    # stance tibia CoM (knee + ct e0)
                           [-lt, -(lf - cf), 0, 0, 0],  # stance femur CoM (hip + cf e1)
                           [-lt, -lf, cT, 0, 0],        # torso CoM (hip + cT e2)
                           [-lt, -lf, 0, cf, 0],        # swing femur CoM
                           [-lt, -lf, 0, lf, ct]])      # swing tibia CoM
        self.c_swing = np.array([-lt, -lf, 0, lf, lt])  # swing ankle P
        self.c_hip = np.array([-lt, -lf, 0, 0, 0])
        self.lengths = (lf, lt, lT)
        self.A = self.C.T @ (self.masses[:, None] * self.C)
        self.b = self.masses @ self.C  # m p_g = sum_k b_k e(phi_k)

    # -- kinematics (stance ankle A at the origin) --
    def com(self, q):
        """Centre of mass (x_g, z_g) [m]."""
        phi = T @ q
        return np.array([self.b @ np.sin(phi), self.b @ np.cos(phi)]) / self.m

    def com_jacobian(self, q):
        """d(x_g, z_g)/dq (2x5)."""
        phi = T @ q
        return np.vstack([self.b * np.cos(phi), -self.b * np.sin(phi)]) @ T / self.m

    def swing_ankle(self, q):
        """Swing ankle P (x, z) [m]."""
        phi = T @ q
        return np.array([self.c_swing @ np.sin(phi), self.c_swing @ np.cos(phi)])

    def swing_ankle_jacobian(self, q):
        """dP/dq (2x5)."""
        phi = T @ q
        return np.vstack([self.c_swing * np.cos(phi), -self.c_swing * np.sin(phi)]) @ T

    # -- dynamics, eq. (1) --
    def mass_matrix(self, q):
        """D(q) [kg m^2] (5x5)."""
        phi = T @ q
        m_phi = self.A * np.cos(phi[:, None] - phi[None, :]) + np.diag(self.inertias)
        return T.T @ m_phi @ T

    def bias(self, q, dq):
        """h(q, qdot): Coriolis, centrifugal and gravity terms [N m]."""
        phi, dphi = T @ q, T @ dq
        c_phi = (self.A * np.sin(phi[:, None] - phi[None, :])) @ (dphi * dphi)
        return T.T @ (c_phi - self.g * self.b * np.sin(phi))

    def spring_force(self, q):
        """h_k(q) = dP_k/dq, eq. (2) [N m]."""
        return self.K * (SPRING_ROW @ q - self.q0) * SPRING_ROW

    def potential_energy(self, q):
        """Gravity V = m g z_g [J]."""
        return self.g * (self.b @ np.cos(T @ q))

    def spring_energy(self, q):
        """P_k = K (q_a - q0)^2 / 2 [J]."""
        return 0.5 * self.K * (SPRING_ROW @ q - self.q0) ** 2

    def energy(self, q, dq):
        """Total energy qdot^T D qdot / 2 + V + P_k [J]."""
        return 0.5 * dq @ self.mass_matrix(q) @ dq + self.potential_energy(q) + self.spring_energy(q)

    def momentum_row(self, q):
        """d5(q), so that sigma_A = d5 qdot (clockwise, about the stance ankle), eq. (3)."""
        return self.mass_matrix(q)[4]

    def passive_acceleration(self, q, dq, torques=None):
        """qddot of eq. (1) with the given joint torques Gamma (4, default 0)."""
        rhs = -self.bias(q, dq) - self.spring_force(q)
        if torques is not None:
            rhs[:4] += torques
        return np.linalg.solve(self.mass_matrix(q), rhs)

    # -- impact, eqs. (9)-(11) --
    def impact(self, q, dq):
        """Plastic impact of the swing ankle: returns (qdot after the impact before the swap,
        velocity of the old stance ankle after the impact (2,), impulse on the swing ankle (2,))."""
        phi = T @ q
        d_e = np.zeros((7, 7))
        d_e[0, 0] = d_e[1, 1] = self.m
        d_e[:2, 2:] = np.vstack([self.b * np.cos(phi), -self.b * np.sin(phi)]) @ T
        d_e[2:, :2] = d_e[:2, 2:].T
        d_e[2:, 2:] = self.mass_matrix(q)
        j = np.hstack([np.eye(2), self.swing_ankle_jacobian(q)])
        kkt = np.block([[d_e, -j.T], [j, np.zeros((2, 2))]])
        dq_e = np.concatenate([[0.0, 0.0], dq])
        sol = np.linalg.solve(kkt, np.concatenate([d_e @ dq_e, [0.0, 0.0]]))
        return sol[2:7], sol[:2], sol[7:]


class Reference:
    """q^d(s) = sum_k a[j][k] s^k (Farrell eq. (29)), 5 quartics."""

    def __init__(self, a):
        a = np.asarray(a, dtype=float)
        if a.shape != (5, 5) or not np.all(np.isfinite(a)):
            _fail("reference", "5x5 finite coefficients", list(a.shape))
        self.a = a
        self.a1 = a[:, 1:] * np.arange(1, 5)           # coefficients of dq^d/ds
        self.a2 = self.a1[:, 1:] * np.arange(1, 4)      # coefficients of d2q^d/ds2

    def __call__(self, s):
        """(q^d, dq^d/ds, d2q^d/ds2) at s."""
        p = s ** np.arange(5)
        return self.a @ p, self.a1 @ p[:4], self.a2 @ p[:3]


def finite_time_psi(y, dy, eps, alpha):
    """psi_i = Psi(y_i, eps_i ydot_i)/eps_i^2, Bhat & Bernstein (1998) with 0 < alpha < 1:
    Psi(x1, x2) = -sign(x2)|x2|^alpha - sign(f)|f|^(alpha/(2-alpha)), f = x1 + sign(x2)|x2|^(2-alpha)/(2-alpha)."""
    x2 = eps * dy
    f = y + np.sign(x2) * np.abs(x2) ** (2.0 - alpha) / (2.0 - alpha)
    return (-np.sign(x2) * np.abs(x2) ** alpha - np.sign(f) * np.abs(f) ** (alpha / (2.0 - alpha))) / (eps * eps)


class ClosedLoop:
    """Time-scaling control of Farrell Sec. III on the 12-state x = [q, qdot, s, sdot]."""

    def __init__(self, rabbit, reference, law):
        self.r, self.ref = rabbit, reference
        kind = law.get("kind") if isinstance(law, dict) else None
        if kind == "finite_time":
            self.eps = _vector(law, "epsilon", 5, "law")
            self.alpha = _vector(law, "alpha", 5, "law")
            if np.any(self.eps <= 0) or np.any(self.alpha <= 0) or np.any(self.alpha >= 1):
                _fail("law", "epsilon > 0 and 0 < alpha < 1", (self.eps.tolist(), self.alpha.tolist()))
            self.psi = lambda y, dy: finite_time_psi(y, dy, self.eps, self.alpha)
        elif kind == "pd":
            kp, kd = _vector(law, "kp", 5, "law"), _vector(law, "kd", 5, "law")
            self.psi = lambda y, dy: -kp * y - kd * dy
        else:
            _fail("law 'kind'", "'finite_time' or 'pd'", kind)
        # Precomputed pieces of the vectorised right-hand side.
        self._A, self._I, self._gb = rabbit.A, np.diag(rabbit.inertias), rabbit.g * rabbit.b

    def rhs(self, t, x):
        """xdot = [qdot, q^d' sddot + v, sdot, sddot] (eqs. (14), (16))."""
        q, dq, s, ds = x[:5], x[5:10], x[10], x[11]
        phi, dphi = T @ q, T @ dq
        diff = phi[:, None] - phi[None, :]
        m_phi = self._A * np.cos(diff) + self._I
        d5 = m_phi.sum(axis=0) @ T                      # 1^T M_phi T (T's 5th column is all ones)
        big_l = ((self._A * np.sin(diff)) @ (dphi * dphi)).sum() - self._gb @ np.sin(phi) \
            + self.r.K * (phi[0] - self.r.q0)          # h_5 + h_k,5
        qd, dqd, ddqd = self.ref(s)
        v = ddqd * ds * ds + self.psi(q - qd, dq - dqd * ds)
        sdd = (-d5 @ v - big_l) / (d5 @ dqd)
        out = np.empty(12)
        out[:5] = dq
        out[5:10] = dqd * sdd + v
        out[10] = ds
        out[11] = sdd
        return out

    def impact_event(self, t, x):
        """Swing-ankle height, shifted up by max(0, 0.5 - s) so that only s > 0.5 counts."""
        phi = T @ x[:5]
        return self.r.c_swing @ np.cos(phi) + max(0.0, 0.5 - x[10])

    impact_event.terminal = True
    impact_event.direction = -1.0

    def reset(self, x):
        """Impact (9), swap E, s+ = 0, sdot+ = d5(q+) qdot+ / (d5(q+) q^d'(0))."""
        dq_after, _, _ = self.r.impact(x[:5], x[5:10])
        q_plus, dq_plus = E @ x[:5], E @ dq_after
        d5 = self.r.momentum_row(q_plus)
        ds_plus = (d5 @ dq_plus) / (d5 @ self.ref(0.0)[1])
        return np.concatenate([q_plus, dq_plus, [0.0, ds_plus]])

    def step(self, x0, t_max, rtol, atol, method="DOP853"):
        """One step from x0 to the impact; returns (solve_ivp result, x_minus, x_plus)."""
        sol = solve_ivp(self.rhs, (0.0, t_max), x0, method=method, rtol=rtol, atol=atol,
                        events=self.impact_event)
        if sol.status != 1 or len(sol.t_events[0]) == 0:
            raise RuntimeError(f"no impact before t_max = {t_max} s (solver: {sol.message})")
        x_minus = sol.y_events[0][0]
        return sol, x_minus, self.reset(x_minus)


def run(d):
    """Runs the input dictionary of the interface and returns the output dictionary."""
    if not isinstance(d, dict):
        _fail("input", "a JSON object", type(d).__name__)
    rabbit = Rabbit(d.get("model") if isinstance(d.get("model"), dict) else {})
    ref = d.get("reference")
    if not isinstance(ref, list) or len(ref) != 5 or any(not isinstance(r, list) or len(r) != 5 for r in ref):
        _fail("input 'reference'", "5 lists of 5 coefficients", ref)
    loop = ClosedLoop(rabbit, Reference(ref), d.get("law"))
    x0 = _vector(d, "x0", 12, "input")
    for k in ("rtol", "atol", "t_max"):
        if not isinstance(d.get(k), (int, float)) or not d[k] > 0:
            _fail(f"input '{k}'", "a number > 0", d.get(k))
    repeat = d.get("repeat", 1)
    if not isinstance(repeat, int) or repeat < 1:
        _fail("input 'repeat'", "an integer >= 1", repeat)
    method = d.get("method", "DOP853")
    if method not in METHODS:
        _fail("input 'method'", " or ".join(METHODS), method)
    cpu = []
    for _ in range(repeat):
        t0 = time.process_time()
        sol, x_minus, x_plus = loop.step(x0, d["t_max"], d["rtol"], d["atol"], method)
        cpu.append(time.process_time() - t0)
    return {"t_impact": float(sol.t_events[0][0]), "x_minus": x_minus.tolist(), "x_plus": x_plus.tolist(),
            "rhs_evaluations": int(sol.nfev), "steps": int(len(sol.t) - 1),
            "seconds_per_step": float(np.mean(cpu)), "method": method}


# -- a hand-made input (for testing the scripts before the C++ driver exists) --
PAPER_MODEL = {"femur_length": 0.4, "tibia_length": 0.4, "torso_length": 0.63, "femur_mass": 6.8,
               "tibia_mass": 3.2, "torso_mass": 17.1, "femur_inertia": 0.47, "tibia_inertia": 0.20,
               "torso_inertia": 1.33, "femur_com": 0.11, "tibia_com": 0.24, "torso_com": 0.24,
               "gravity": 9.81, "stiffness": 50.0, "offset": 3.3}


def leg_angles(hip, ankle, lf, lt):
    """Absolute (femur hip->knee, tibia knee->ankle) clockwise angles of a leg from hip to ankle,
    knee bent forward (+x)."""
    d = np.asarray(ankle, float) - np.asarray(hip, float)
    r = np.hypot(*d)
    if not abs(lf - lt) < r < lf + lt:
        _fail("leg_angles", f"a hip-ankle distance in ({abs(lf - lt)}, {lf + lt})", r)
    base = math.atan2(d[0], d[1])                       # clockwise angle of hip -> ankle
    bend = math.acos((lf * lf + r * r - lt * lt) / (2 * lf * r))
    # A counterclockwise turn (smaller clockwise angle) of a downward segment moves it to +x.
    knee = np.asarray(hip, float) + lf * np.array([math.sin(base - bend), math.cos(base - bend)])
    kd = np.asarray(ankle, float) - knee
    hk = knee - np.asarray(hip, float)
    return math.atan2(hk[0], hk[1]) % (2 * math.pi), math.atan2(kd[0], kd[1]) % (2 * math.pi)


def configuration(hip, swing_ankle, torso, lf=0.4, lt=0.4):
    """q from the hip position, the swing ankle position (stance ankle at 0) and q5."""
    f_st, t_st = leg_angles(hip, (0.0, 0.0), lf, lt)
    f_sw, t_sw = leg_angles(hip, swing_ankle, lf, lt)
    return np.array([f_st - torso, t_st - f_st, f_sw - torso, t_sw - f_sw, torso])


def quartic(q_i, q_int, q_f, dq_i, dq_f):
    """Coefficients (5x5) of the quartics with q(0), q(0.5), q(1), q'(0), q'(1) given."""
    rows = [[1, 0, 0, 0, 0], [1, .5, .25, .125, .0625], [1, 1, 1, 1, 1], [0, 1, 0, 0, 0], [0, 1, 2, 3, 4]]
    return np.linalg.solve(np.array(rows, float), np.vstack([q_i, q_int, q_f, dq_i, dq_f])).T


def example_input(stiffness=50.0, offset=3.3, law="finite_time"):
    """A hand-made step (step length 0.5 m, hips at 0.72-0.78 m) with q^d(0) = E q^d(1) and
    dq^d(0)/ds = alpha E Delta(q^d(1)) dq^d(1)/ds (eq. (12), alpha = 1), started slightly off the
    reference with sdot(0) = 2.5/s."""
    model = dict(PAPER_MODEL, stiffness=stiffness, offset=offset)
    rabbit = Rabbit(model)
    q_f = configuration((0.25, 0.72), (0.5, 0.0), 0.1)
    q_int = configuration((0.0, 0.78), (0.0, 0.12), 0.05)
    q_i = E @ q_f
    dq_f = (q_f - q_int) / 0.5
    dq_after, _, _ = rabbit.impact(q_f, dq_f)
    a = quartic(q_i, q_int, q_f, E @ dq_after, dq_f)
    ref = Reference(a)
    qd, dqd, _ = ref(0.0)
    ds0 = 2.5
    dy = np.array([0.01, -0.01, 0.02, 0.0, -0.01])
    x0 = np.concatenate([qd + 0.5 * dy, dqd * ds0 - dy, [0.0, ds0]])
    law_d = ({"kind": "finite_time", "epsilon": [0.05] * 5, "alpha": [0.9] * 5} if law == "finite_time"
             else {"kind": "pd", "kp": [400.0] * 5, "kd": [40.0] * 5})
    return {"model": model, "reference": a.tolist(), "law": law_d, "x0": x0.tolist(), "rtol": 1e-8,
            "atol": 1e-10, "t_max": 2.0, "repeat": 5, "method": "DOP853"}


def main(argv):
    try:
        if len(argv) == 3 and argv[1] == "--write-example":
            with open(argv[2], "w") as f:
                json.dump(example_input(), f, indent=1)
            return 0
        if len(argv) != 3:
            print(__doc__.split("\n\n")[1], file=sys.stderr)
            return 2
        with open(argv[1]) as f:
            d = json.load(f)
        out = run(d)
        with open(argv[2], "w") as f:
            json.dump(out, f, indent=1)
        return 0
    except (ValueError, RuntimeError, OSError) as e:
        print(f"rabbit_peer.py: {e}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
