#!/usr/bin/python3
"""Self-test of scripts/rabbit_peer.py, the scipy peer of the RABBIT time-scaling closed loop
(Farrell et al., Secs. II-III). Run with Debian's /usr/bin/python3 (numpy, scipy):

  /usr/bin/python3 apps/tests/rabbit_peer_test.py [-v]

Every number checked has an independent source: the paper's Table I / the stated model data
(closed-form D at the upright posture), kinematics written out link by link in this file and
differentiated by complex steps (kinetic energy, angular momenta, ankle velocities), conservation
laws (energy of the passive system, eq. (4) angular-momentum balance, angular momentum about the
impacting ankle, eqs. (10)-(11)), the reduced dynamics of Sec. IV (eqs. (19)-(20)) and eq. (12)
(sdot+ = sdot-/alpha) on a reference built to satisfy it.
"""

import json
import math
import os
import subprocess
import sys
import tempfile
import unittest

try:
    import numpy as np
    from scipy.integrate import quad, solve_ivp
except ImportError as exc:  # CTest skips on 77 (SKIP_RETURN_CODE) without python3-numpy/-scipy
    print(f"rabbit_peer_test.py: skipped, {exc}")
    sys.exit(77)

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCRIPT = os.path.join(ROOT, "scripts", "rabbit_peer.py")
sys.path.insert(0, os.path.join(ROOT, "scripts"))
import rabbit_peer as rp  # noqa: E402

MODEL = dict(rp.PAPER_MODEL, stiffness=50.0, offset=3.3)
LF, LT, LTORSO = 0.4, 0.4, 0.63
CF, CT, CTORSO = 0.11, 0.24, 0.24
MF, MT, MTORSO = 6.8, 3.2, 17.1
IF, IT, ITORSO = 0.47, 0.20, 1.33
G = 9.81
Q_TILTED = np.array([math.pi - 0.3, 0.4, math.pi + 0.25, 0.35, 0.12])
DQ_TILTED = np.array([0.8, -1.1, 1.5, -0.7, 0.6])


def e(psi):
    """Direction of a segment at clockwise angle psi from the upward vertical."""
    return np.array([np.sin(psi), np.cos(psi)])


def bodies(q):
    """(mass, inertia, CoM position, absolute angle) of the five links and the swing ankle,
    walking the chain from the stance ankle A = 0 (independent of rabbit_peer's matrices)."""
    q1, q2, q3, q4, q5 = q
    tib_st, fem_st, fem_sw, tib_sw = q1 + q2 + q5, q1 + q5, q3 + q5, q3 + q4 + q5
    knee_st = -LT * e(tib_st)                # ankle = knee + LT e(tibia angle)
    hip = knee_st - LF * e(fem_st)           # knee = hip + LF e(femur angle)
    knee_sw = hip + LF * e(fem_sw)
    ankle_sw = knee_sw + LT * e(tib_sw)
    links = [(MT, IT, knee_st + CT * e(tib_st), tib_st), (MF, IF, hip + CF * e(fem_st), fem_st),
             (MTORSO, ITORSO, hip + CTORSO * e(q5), q5), (MF, IF, hip + CF * e(fem_sw), fem_sw),
             (MT, IT, knee_sw + CT * e(tib_sw), tib_sw)]
    return links, ankle_sw


def velocities(q, dq):
    """Complex-step time derivatives of the CoM positions, link angles and swing ankle."""
    h = 1e-30
    links, ankle = bodies(q + 1j * h * dq)
    return [(np.imag(p) / h, np.imag(a) / h) for _, _, p, a in links], np.imag(ankle) / h


def kinetic_energy(q, dq, base_velocity=np.zeros(2)):
    links, _ = bodies(q)
    vel, _ = velocities(q, dq)
    return sum(0.5 * m * np.sum((base_velocity + v) ** 2) + 0.5 * inertia * w * w
               for (m, inertia, _, _), (v, w) in zip(links, vel))


def angular_momentum(q, dq, point, base_velocity=np.zeros(2)):
    """Clockwise angular momentum about `point` (positions relative to the stance ankle)."""
    links, _ = bodies(q)
    vel, _ = velocities(q, dq)
    total = 0.0
    for (m, inertia, p, _), (v, w) in zip(links, vel):
        r, u = p - point, base_velocity + v
        total += -m * (r[0] * u[1] - r[1] * u[0]) + inertia * w  # clockwise = -(r x u)
    return total


class Dynamics(unittest.TestCase):
    def setUp(self):
        self.r = rp.Rabbit(MODEL)

    def test_mass_matrix_symmetric_positive_definite(self):
        rng = np.random.default_rng(15)
        for _ in range(50):
            q = rng.uniform(-math.pi, math.pi, 5)
            d = self.r.mass_matrix(q)
            self.assertLess(np.max(np.abs(d - d.T)), 1e-14 * np.max(np.abs(d)))
            self.assertGreater(np.min(np.linalg.eigvalsh(d)), 1e-3)

    def test_upright_closed_form(self):
        # Upright: every CoM on the vertical through A; d55 = sum I + sum m r^2 (parallel axes).
        up = np.array([math.pi, 0.0, math.pi, 0.0, 0.0])
        heights = {"st_tib": LT - CT, "st_fem": LT + LF - CF, "torso": LT + LF + CTORSO,
                   "sw_fem": LT + LF - CF, "sw_tib": LT - CT}
        d55 = (2 * IT + 2 * IF + ITORSO + MT * heights["st_tib"] ** 2 + MF * heights["st_fem"] ** 2
               + MTORSO * heights["torso"] ** 2 + MF * heights["sw_fem"] ** 2 + MT * heights["sw_tib"] ** 2)
        self.assertAlmostEqual(self.r.mass_matrix(up)[4, 4], d55, delta=1e-12 * d55)
        m = 2 * MT + 2 * MF + MTORSO
        z_g = (2 * MT * heights["st_tib"] + 2 * MF * heights["st_fem"] + MTORSO * heights["torso"]) / m
        np.testing.assert_allclose(self.r.com(up), [0.0, z_g], atol=1e-14)
        np.testing.assert_allclose(self.r.swing_ankle(up), [0.0, 0.0], atol=1e-14)
        # Upright and at rest: gravity exerts no torque on any joint; the spring only where q_a enters.
        h = self.r.bias(up, np.zeros(5)) + self.r.spring_force(up)
        np.testing.assert_allclose(h, 50.0 * (math.pi - 3.3) * np.array([1, 1, 0, 0, 1]), atol=1e-12)

    def test_kinetic_energy_matches_link_by_link_kinematics(self):
        rng = np.random.default_rng(4)
        for _ in range(20):
            q, dq = rng.uniform(-math.pi, math.pi, 5), rng.normal(0, 2, 5)
            t_ref = kinetic_energy(q, dq)
            self.assertAlmostEqual(0.5 * dq @ self.r.mass_matrix(q) @ dq, t_ref, delta=1e-12 * t_ref)
            _, ankle = bodies(q)
            np.testing.assert_allclose(self.r.swing_ankle(q), ankle, atol=1e-14)
            _, v_ankle = velocities(q, dq)
            np.testing.assert_allclose(self.r.swing_ankle_jacobian(q) @ dq, v_ankle, atol=1e-12)

    def _passive(self, t_end, torques=None, bias=None, extra=None):
        r = self.r
        bias = bias or r.bias

        def f(t, x):
            q, dq = x[:5], x[5:10]
            rhs = -bias(q, dq) - r.spring_force(q)
            if torques is not None:
                rhs[:4] += torques
            out = [dq, np.linalg.solve(r.mass_matrix(q), rhs)]
            if extra:
                out.append([extra(q)])
            return np.concatenate(out)

        x0 = np.concatenate([Q_TILTED, DQ_TILTED] + ([[0.0]] if extra else []))
        return solve_ivp(f, (0.0, t_end), x0, method="DOP853", rtol=1e-12, atol=1e-12, dense_output=True)

    def test_passive_energy_conserved(self):
        sol = self._passive(0.5)
        self.assertEqual(sol.status, 0)
        energy = [self.r.energy(x[:5], x[5:10]) for x in sol.y.T]
        self.assertLess(np.max(np.abs(np.array(energy) - energy[0])), 1e-8)
        # The energy ingredients are the independent ones: link-by-link kinetic energy.
        x = sol.y[:, -1]
        self.assertAlmostEqual(0.5 * x[5:10] @ self.r.mass_matrix(x[:5]) @ x[5:10],
                               kinetic_energy(x[:5], x[5:10]), delta=1e-10)
        # Negative control: the same check without the Coriolis/centrifugal terms fails.
        no_coriolis = self._passive(0.5, bias=lambda q, dq: self.r.bias(q, 0 * dq))
        drift = [self.r.energy(x[:5], x[5:10]) - energy[0] for x in no_coriolis.y.T]
        self.assertGreater(np.max(np.abs(drift)), 1e-2)

    def test_eq4_angular_momentum_balance(self):
        # sigma_A(t) - sigma_A(0) = int_0^t (m g x_g - K (q_a - q0)) dt, for any joint torques.
        r = self.r
        balance = lambda q: r.m * G * r.com(q)[0] - 50.0 * (q[0] + q[1] + q[4] - 3.3)  # noqa: E731
        for torques in (None, np.array([20.0, -15.0, 10.0, 5.0])):
            sol = self._passive(0.5, torques=torques, extra=balance)
            sigma = [angular_momentum(x[:5], x[5:10], np.zeros(2)) for x in sol.y.T]
            np.testing.assert_allclose(np.array(sigma) - sigma[0], sol.y[10], atol=1e-9)
            # sigma_A = d5 qdot (eq. (3)) against the link-by-link momentum.
            x = sol.y[:, -1]
            self.assertAlmostEqual(r.momentum_row(x[:5]) @ x[5:10], sigma[-1], delta=1e-10)


class Impact(unittest.TestCase):
    def test_momentum_about_impacting_ankle_and_ankle_at_rest(self):
        r = rp.Rabbit(MODEL)
        d = rp.example_input()
        ref = rp.Reference(d["reference"])
        q, dqds, _ = ref(1.0)
        rng = np.random.default_rng(9)
        for dq in (2.0 * dqds, 2.0 * dqds + rng.normal(0, 0.3, 5)):
            p = r.swing_ankle(q)
            self.assertAlmostEqual(p[1], 0.0, delta=1e-12)
            dq_after, v_base, impulse = r.impact(q, dq)
            sigma_minus = angular_momentum(q, dq, p)
            sigma_plus = angular_momentum(q, dq_after, p, v_base)
            self.assertAlmostEqual(sigma_plus, sigma_minus, delta=1e-10 * abs(sigma_minus))
            # Eq. (11): sigma_A+ = sigma_A- + m (x_P - x_A) zdot_g-, sigma_A+ = d5(q+) qdot+ after the swap.
            zdot_g = r.com_jacobian(q)[1] @ dq
            q_plus, dq_plus = rp.E @ q, rp.E @ dq_after
            sigma_eq11 = r.momentum_row(q) @ dq + r.m * p[0] * zdot_g
            self.assertAlmostEqual(r.momentum_row(q_plus) @ dq_plus, sigma_eq11, delta=1e-10 * abs(sigma_eq11))
            self.assertAlmostEqual(sigma_eq11, sigma_minus, delta=1e-10 * abs(sigma_minus))
            # The impacting ankle is at rest after the impact (base velocity + its own motion).
            _, v_ankle = velocities(q, dq_after)
            np.testing.assert_allclose(v_base + v_ankle, [0.0, 0.0], atol=1e-12)
            # A plastic impact loses kinetic energy; the impulse pushes the ankle up.
            self.assertLess(kinetic_energy(q, dq_after, v_base), kinetic_energy(q, dq))
            self.assertGreater(impulse[1], 0.0)


def run_closed_loop(d, t_end=None, dense=True):
    loop = rp.ClosedLoop(rp.Rabbit(d["model"]), rp.Reference(d["reference"]), d["law"])
    return loop, solve_ivp(loop.rhs, (0.0, t_end or d["t_max"]), np.array(d["x0"]), method="DOP853",
                           rtol=1e-10, atol=1e-12, events=loop.impact_event, dense_output=dense)


class FiniteTimeTracking(unittest.TestCase):
    def test_output_reaches_zero_in_finite_time_then_tracks(self):
        d = rp.example_input()
        loop, sol = run_closed_loop(d)
        # Precondition of eq. (16): I(s) = d5(q^d(s)) dq^d/ds keeps one sign (here > 10 kg m^2/s).
        i_s = [loop.r.momentum_row(loop.ref(s)[0]) @ loop.ref(s)[1] for s in np.linspace(0.0, 1.0, 101)]
        self.assertGreater(min(i_s), 10.0)
        self.assertEqual(sol.status, 1)
        t_imp = sol.t_events[0][0]
        ts = np.linspace(0.0, t_imp, 2001)
        xs = sol.sol(ts)
        y = np.array([x[:5] - loop.ref(x[10])[0] for x in xs.T])
        small = np.max(np.abs(y), axis=1) < 1e-8
        self.assertGreater(np.max(np.abs(y[0])), 1e-3)
        first = int(np.argmax(small))
        self.assertTrue(small[first])
        t_conv = ts[first]
        self.assertLess(t_conv, 0.5 * t_imp)
        self.assertTrue(np.all(small[first:]), "y leaves 1e-8 after converging")
        # Finite time, not asymptotic: y is at rounding level (< 1e-12) over the last 40 % of the step.
        self.assertLess(np.max(np.abs(y[ts > 0.6 * t_imp])), 1e-12)
        # A PD law of the same bandwidth (omega = 1/eps = 20/s, critically damped) is still far off.
        d_pd = dict(d, law={"kind": "pd", "kp": [400.0] * 5, "kd": [40.0] * 5})
        loop_pd, sol_pd = run_closed_loop(d_pd)
        x = sol_pd.sol(t_conv)
        self.assertGreater(np.max(np.abs(x[:5] - loop_pd.ref(x[10])[0])), 1e-6)
        # Once on the reference: eq. (19), sigma_A^2/2 + V(s) constant, with V of eq. (20) by quadrature.
        r, ref = loop.r, loop.ref

        def integrand(s):
            qd, dqd, _ = ref(s)
            return (r.momentum_row(qd) @ dqd) * (r.K * (qd[0] + qd[1] + qd[4] - r.q0) - r.m * G * r.com(qd)[0])

        def invariant(x):
            return 0.5 * (r.momentum_row(x[:5]) @ x[5:10]) ** 2 + quad(integrand, 0.0, x[10], epsabs=1e-12)[0]

        values = [invariant(x) for x in xs[:, first::200].T]
        self.assertLess(max(values) - min(values), 1e-6 * abs(values[0]))
        # The impact happens on the reference at s = 1, where the swing ankle reaches the ground.
        self.assertAlmostEqual(sol.y_events[0][0][10], 1.0, delta=1e-7)


def read_json(path):
    with open(path) as f:
        return json.load(f)


def write_json(d, path):
    with open(path, "w") as f:
        json.dump(d, f)


class CommandLine(unittest.TestCase):
    def test_example_round_trip(self):
        with tempfile.TemporaryDirectory() as tmp:
            inp, out = os.path.join(tmp, "in.json"), os.path.join(tmp, "out.json")
            subprocess.run([sys.executable, SCRIPT, "--write-example", inp], check=True)
            d = read_json(inp)
            d["repeat"] = 2
            write_json(d, inp)
            p = subprocess.run([sys.executable, SCRIPT, inp, out], capture_output=True, text=True, timeout=300)
            self.assertEqual(p.returncode, 0, p.stderr)
            r = read_json(out)
            self.assertEqual(set(r), {"t_impact", "x_minus", "x_plus", "rhs_evaluations", "steps",
                                      "seconds_per_step", "method"})
            self.assertEqual(r["method"], "DOP853")
            self.assertTrue(0.0 < r["t_impact"] < d["t_max"])
            self.assertGreater(r["rhs_evaluations"], r["steps"])
            self.assertGreater(r["seconds_per_step"], 0.0)
            xm, xp = np.array(r["x_minus"]), np.array(r["x_plus"])
            self.assertAlmostEqual(xm[10], 1.0, delta=1e-6)
            self.assertEqual(xp[10], 0.0)
            np.testing.assert_allclose(xp[:5], rp.E @ xm[:5], atol=0)
            # Eq. (12) holds for the example with alpha = 1, so sdot+ = sdot-/alpha = sdot-.
            self.assertAlmostEqual(xp[11], xm[11], delta=1e-6 * xm[11])

    def test_misuse_is_reported(self):
        with tempfile.TemporaryDirectory() as tmp:
            inp, out = os.path.join(tmp, "in.json"), os.path.join(tmp, "out.json")
            for key, value, message in (("reference", [[0.0] * 5] * 4, "expected 5 lists of 5"),
                                        ("x0", [0.0] * 11, "expected a list of 12"),
                                        ("method", "RK23", "expected DOP853 or LSODA or Radau"),
                                        ("law", {"kind": "pid"}, "expected 'finite_time' or 'pd'")):
                d = dict(rp.example_input(), **{key: value})
                write_json(d, inp)
                p = subprocess.run([sys.executable, SCRIPT, inp, out], capture_output=True, text=True, timeout=60)
                self.assertEqual(p.returncode, 1)
                self.assertIn(message, p.stderr)
                self.assertEqual(len(p.stderr.strip().splitlines()), 1)


if __name__ == "__main__":
    unittest.main()
