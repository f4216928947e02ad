#!/usr/bin/python3
"""Independent peer solve of soilpen's rigid 1-D penetration ODE with SciPy's solve_ivp.

Reads the problem soilpen exports (`soilpen simulate --no-cap --export-ode FILE.json`):
    m dv/dt = -F(z, v) + m g_path,   dz/dt = v,
    F(z, v) = R G0(z) + B rho v^2 G2(z) + C v G1(z)   for v > 0 (0 otherwise),
with the nose's load moments G_k(z) tabulated over the nose length (constant beyond it), and
the stop rule v = v_stop (or t = t_max). The moments are interpolated by cubic splines; the
kink at full embedment (z = nose length) is an event where the integration restarts, as in
soilpen. The reference: DOP853 at rtol 1e-12, atol 1e-15 m and m/s (a tight tolerance:
the peer's own error is far below the 1e-5 agreement target).

A tight tolerance is not what a user of SciPy would pay for the accuracy soilpen gives, so
the peer is also timed at a matched accuracy: for each of RK45, DOP853 and LSODA, a sweep of
rtol = 1e-2, 3e-3, 1e-3, ... 1e-12 (atol = 1e-3 rtol, in m and m/s) finds the loosest rtol
from which on (it and every tighter one of the sweep) the depth is within --match (1e-7)
relative of the reference; the fastest of the three at its matched rtol is the peer's best.

Prints JSON: the peer's path and depth, soilpen's, their relative differences, the median
wall time of one reference solve over --repeat solves (spline set-up excluded, as soilpen's
per-solve time excludes its nose table), and the sweep ("matched": per method its rtol,
depth error and median time; "best": the fastest). Uses Debian's python3-scipy
(/usr/bin/python3; tools/peer installs it).
"""
import argparse
import json
import math
import statistics
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp
from scipy.interpolate import CubicSpline


def load(path):
    with open(path, encoding="utf-8") as f:
        return json.load(f)


class Problem:
    def __init__(self, p):
        self.m = p["mass_kg"]
        self.g = p["gravity_along_path_mps2"]
        self.v0 = p["impact_velocity_mps"]
        self.v_stop = p["stop_velocity_mps"]
        self.t_max = p["t_max_s"]
        law = p["law"]
        self.R = law["static_Pa"]
        self.B_rho = law["inertial_B"] * law["density_kg_m3"]
        self.C = law["linear_Pa_s_per_m"]
        self.L = p["nose_length_m"]
        mom = p["moments"]
        z = np.asarray(mom["z_m"])
        self.splines = [CubicSpline(z, np.asarray(mom[k])) for k in ("G0_m2", "G1_m2", "G2_m2")]
        self.full = [float(mom[k][-1]) for k in ("G0_m2", "G1_m2", "G2_m2")]

    def moments(self, z, embedded):
        if embedded:
            return self.full
        zc = min(max(z, 0.0), self.L)
        return [float(s(zc)) for s in self.splines]

    def force(self, z, v, embedded):
        if v <= 0:
            return 0.0
        g0, g1, g2 = self.moments(z, embedded)
        return self.R * g0 + self.B_rho * v * v * g2 + self.C * v * g1

    def solve(self, method="DOP853", rtol=1e-12, atol=1e-15):
        """Returns (path, time, reason)."""
        t, y = 0.0, [0.0, self.v0]
        if self.v0 <= self.v_stop:
            return 0.0, 0.0, "stop_velocity"
        embedded = False
        while True:
            def rhs(_t, s, emb=embedded):
                return [s[1], -self.force(s[0], s[1], emb) / self.m + self.g]

            def stop(_t, s):
                return s[1] - self.v_stop
            stop.terminal, stop.direction = True, -1

            def full(_t, s):
                return s[0] - self.L
            full.terminal, full.direction = True, 1

            events = [stop] if embedded else [stop, full]
            sol = solve_ivp(rhs, (t, self.t_max), y, method=method, rtol=rtol,
                            atol=[atol, atol], events=events)
            if sol.status == -1:
                raise RuntimeError("solve_ivp failed: " + sol.message)
            if sol.status == 0:  # reached t_max
                return float(sol.y[0, -1]), float(sol.t[-1]), "t_max"
            if len(sol.t_events[0]) > 0:
                return float(sol.y_events[0][0][0]), float(sol.t_events[0][0]), "stop_velocity"
            # full embedment: restart past the kink
            t = float(sol.t_events[1][0])
            y = [float(v) for v in sol.y_events[1][0]]
            embedded = True


def median_time(solve, repeat):
    times = []
    for _ in range(max(1, repeat)):
        start = time.perf_counter()
        solve()
        times.append(time.perf_counter() - start)
    return times


# The sweep's tolerances, loosest first: 1e-2, 3e-3, 1e-3, ..., 1e-12.
SWEEP = [m * 10.0 ** -e for e in range(2, 13) for m in (3.0, 1.0)][1:]


def matched(prob, reference_path, match, repeat):
    """Per method, the loosest rtol of SWEEP from which on the path is within `match` of the
    reference (monotone: a loose rtol whose error happens to be small is not taken), and
    the median time of a solve there."""
    out = {}
    for method in ("RK45", "DOP853", "LSODA"):
        errors = []
        for rtol in SWEEP:
            try:
                path = prob.solve(method, rtol, 1e-3 * rtol)[0]
                errors.append(abs(path - reference_path) / abs(reference_path))
            except RuntimeError:
                errors.append(math.inf)
        chosen = None
        for i in range(len(SWEEP) - 1, -1, -1):  # from the tightest: extend while within
            if errors[i] > match:
                break
            chosen = i
        if chosen is None:
            out[method] = {"rtol": None, "note": f"no rtol down to 1e-12 within {match:g}"}
            continue
        rtol = SWEEP[chosen]
        times = median_time(lambda: prob.solve(method, rtol, 1e-3 * rtol), repeat)
        out[method] = {"rtol": rtol, "atol": 1e-3 * rtol, "path_rel_error": errors[chosen],
                       "solve_median_s": statistics.median(times)}
    timed = [(v["solve_median_s"], k) for k, v in out.items() if v.get("rtol") is not None]
    best = min(timed)[1] if timed else None
    return out, best


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("problem", help="JSON from soilpen simulate --no-cap --export-ode")
    ap.add_argument("--repeat", type=int, default=20, help="timed solves (median reported)")
    ap.add_argument("--match", type=float, default=1e-7,
                    help="matched accuracy: relative depth error against the reference")
    args = ap.parse_args()
    p = load(args.problem)
    prob = Problem(p)
    path, t_stop, reason = prob.solve()  # warm-up, and the answer
    times = median_time(prob.solve, args.repeat)
    sweep, best = matched(prob, path, args.match, args.repeat)
    angle = math.radians(p["impact_angle_deg"])
    depth = path * math.sin(angle)
    ref = p["soilpen"]
    out = {
        "peer": "scipy.integrate.solve_ivp DOP853 rtol 1e-12",
        "scipy_path_m": path,
        "scipy_depth_m": depth,
        "scipy_time_s": t_stop,
        "scipy_stop_reason": reason,
        "soilpen_path_m": ref["path_m"],
        "soilpen_time_s": ref["time_s"],
        "soilpen_stop_reason": ref["stop_reason"],
        "path_rel_diff": abs(ref["path_m"] - path) / abs(path) if path != 0 else abs(ref["path_m"]),
        "soilpen_depth_m": ref["depth_m"],
        "depth_rel_diff": (abs(ref["depth_m"] - depth) / abs(depth) if depth != 0
                           else abs(ref["depth_m"])),
        "scipy_solve_median_s": statistics.median(times),
        "scipy_solve_min_s": min(times),
        "scipy_solve_max_s": max(times),
        "repeat": len(times),
        "match_rel": args.match,
        "matched": sweep,
        "best": best,
        "best_rtol": sweep[best]["rtol"] if best else None,
        "best_solve_median_s": sweep[best]["solve_median_s"] if best else None,
    }
    json.dump(out, sys.stdout, indent=1)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
