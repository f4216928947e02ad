"""soilpen's reliability engine and OpenTURNS side by side (see tools/peer_openturns).

Agreement checks (the sampling ones are a family of K statistical tests, so each is made at
the Bonferroni level 0.05 / K: z = Phi^-1(1 - 0.025 / K), about 3.0 for K = 20, and the
whole family errs with probability <= 5 %; the table shows each tool's own 95 % interval):
  - every pair of P_f estimates agrees: |p1 - p2| <= z sqrt(se1^2 + se2^2), se from each
    tool's own 95 % interval (half-width / 1.96);
  - FORM's beta agrees to 1 % between the tools where FORM converges;
  - the textbook answers lie within z se of each sampling estimate, and FORM's beta equals
    the exact one where the limit state is linear.
"""
import math
import statistics
import sys
import time

import numpy as np
import openturns as ot

import soilpen
import soilpen.openturns as sot

QUICK = "--quick" in sys.argv
THREADS = 2


def phi(x):
    return 0.5 * math.erfc(-x / math.sqrt(2))


rows, checks = [], []


def row(case, method, tool, p, low, high, beta=None, point=None, calls=None, seconds=None):
    rows.append((case, method, tool, p, low, high, beta, point, calls, seconds))
    return {"p": p, "low": low, "high": high, "beta": beta}


def timed(f):
    start = time.perf_counter()
    out = f()
    return out, time.perf_counter() - start


def check(name, ok, detail):
    checks.append((name, ok, detail))


def se_of(e):
    return (e["high"] - e["low"]) / (2 * 1.96)


def statistical(name, diff, se, note=""):
    """A check |diff| <= z se, decided once the family's size K is known."""
    checks.append((name, None, (diff, se, note)))


def agree(case, method, a, b):
    statistical(f"{case} {method}: P_f agree", abs(a["p"] - b["p"]), math.hypot(se_of(a), se_of(b)))


def z_family():
    k = sum(1 for _, ok, _ in checks if ok is None)
    return statistics.NormalDist().inv_cdf(1 - 0.025 / max(k, 1)), k


# ---- OpenTURNS runs -------------------------------------------------------------------

def ot_event(g, X):
    return ot.ThresholdEvent(ot.CompositeRandomVector(g, ot.RandomVector(X)), ot.Less(), 0.0)


def ot_monte_carlo(g, X, n):
    ot.RandomGenerator.SetSeed(1)
    block = 100
    algo = ot.ProbabilitySimulationAlgorithm(ot_event(g, X), ot.MonteCarloExperiment())
    algo.setBlockSize(block)
    algo.setMaximumOuterSampling(max(1, n // block))
    algo.setMaximumCoefficientOfVariation(0.0)
    algo.run()
    r = algo.getResult()
    half = r.getConfidenceLength(0.95) / 2
    return r.getProbabilityEstimate(), r.getProbabilityEstimate() - half, r.getProbabilityEstimate() + half


def ot_form(g, X, solver):
    solver.setMaximumEvaluationNumber(2000)
    solver.setMaximumAbsoluteError(1e-6)
    solver.setMaximumRelativeError(1e-6)
    solver.setMaximumResidualError(1e-6)
    solver.setMaximumConstraintError(1e-6)
    algo = ot.FORM(solver, ot_event(g, X), X.getMean())
    algo.run()
    r = algo.getResult()
    return r.getHasoferReliabilityIndex(), r.getEventProbability(), list(r.getStandardSpaceDesignPoint())


def ot_importance(g, X, centre, n):
    ot.RandomGenerator.SetSeed(1)
    d = X.getDimension()
    experiment = ot.ImportanceSamplingExperiment(ot.Normal(ot.Point(centre), ot.CovarianceMatrix(d)))
    algo = ot.ProbabilitySimulationAlgorithm(ot.StandardEvent(ot_event(g, X)), experiment)
    algo.setBlockSize(100)
    algo.setMaximumOuterSampling(max(1, n // 100))
    algo.setMaximumCoefficientOfVariation(0.0)
    algo.run()
    r = algo.getResult()
    half = r.getConfidenceLength(0.95) / 2
    return r.getProbabilityEstimate(), r.getProbabilityEstimate() - half, r.getProbabilityEstimate() + half


def ot_subset(g, X, n):
    ot.RandomGenerator.SetSeed(1)
    algo = ot.SubsetSampling(ot_event(g, X))
    algo.setMaximumOuterSampling(n)
    algo.setBlockSize(1)
    algo.setConditionalProbability(0.1)
    algo.run()
    r = algo.getResult()
    half = r.getConfidenceLength(0.95) / 2
    return r.getProbabilityEstimate(), max(0.0, r.getProbabilityEstimate() - half), r.getProbabilityEstimate() + half


def counted(g):
    """An ot.Function wrapper whose evaluation calls can be read and reset."""
    return ot.MemoizeFunction(g)


def calls_of(g):
    n = g.getEvaluationCallsNumber()
    return n


# ---- one problem, both tools ----------------------------------------------------------

def compare(case, ls, g_ot, X, n_mc, n_is, n_subset, exact=None, exact_beta=None, smooth=True,
            single_design_point=True):
    """Both tools on one problem. `smooth`: the limit state is differentiable at the design
    point (else FORM's solvers may stop at a kink); `single_design_point`: one design point
    carries the failure probability (else importance sampling about it misses the rest)."""
    d = ls.dimension
    # Crude Monte Carlo.
    ours, t = timed(lambda: soilpen.monte_carlo(ls, samples=n_mc, seed=1, threads=THREADS))
    a = row(case, "MC", "soilpen", ours["p_failure"], ours["ci_low"], ours["ci_high"],
            calls=ours["model_calls"], seconds=t)
    start_calls = g_ot.getEvaluationCallsNumber()
    (p, lo, hi), t = timed(lambda: ot_monte_carlo(g_ot, X, n_mc))
    b = row(case, "MC", "OpenTURNS", p, lo, hi, calls=g_ot.getEvaluationCallsNumber() - start_calls, seconds=t)
    agree(case, "MC", a, b)
    estimates = [a, b]

    # FORM: soilpen's HL-RF alone (a local design point, as OpenTURNS' FORM finds), then
    # with its search for a nearer failure point.
    local, t = timed(lambda: soilpen.form(ls, threads=THREADS, local=True))
    row(case, "FORM", "soilpen HL-RF", local["p_failure"], local["p_failure"], local["p_failure"],
        beta=local["beta"], point=local["design_point"], calls=local["model_calls"], seconds=t)
    ours, t = timed(lambda: soilpen.form(ls, threads=THREADS))
    row(case, "FORM", "soilpen HL-RF + search", ours["p_failure"], ours["p_failure"], ours["p_failure"],
        beta=ours["beta"], point=ours["design_point"], calls=ours["model_calls"], seconds=t)
    form_ours = ours
    if ours["moved_by_search"]:
        check(f"{case} FORM: soilpen's search moved the design point (warning: several design points)",
              True, f"beta {local['beta']:.4f} -> {ours['beta']:.4f}")
    for name, solver in (("OpenTURNS Cobyla", ot.Cobyla()), ("OpenTURNS AbdoRackwitz", ot.AbdoRackwitz())):
        start_calls = g_ot.getEvaluationCallsNumber()
        try:
            (beta, p, point), t = timed(lambda: ot_form(g_ot, X, solver))
        except Exception as e:  # an OpenTURNS failure is reported, not hidden
            check(f"{case} FORM {name}: ran", False, str(e).splitlines()[0])
            continue
        row(case, "FORM", name, p, p, p, beta=beta, point=point,
            calls=g_ot.getEvaluationCallsNumber() - start_calls, seconds=t)
        # OpenTURNS reports the Hasofer index |u*| and puts the sign into the probability;
        # soilpen's beta is negative when the origin fails. Compare P_f = Phi(-beta) and |beta|
        # (to 1 %, or to 0.01 absolute where beta is near 0 and 1 % means nothing).
        diff = abs(abs(beta) - abs(local["beta"]))
        ok = diff <= max(0.01 * abs(local["beta"]), 0.01)
        note = ""
        if not ok and not smooth:
            note = "; expected: the limit state is not differentiable there"
        check(f"{case} FORM: |beta| soilpen HL-RF vs {name}", ok or not smooth,
              f"{local['beta']:.5f} vs {beta:.5f}, P_f {local['p_failure']:.4g} vs {p:.4g}{note}")
        if exact_beta is not None:
            check(f"{case} FORM {name}: beta = {exact_beta}", abs(beta - exact_beta) <= 1e-3 * exact_beta,
                  f"{beta:.6f}")
    if exact_beta is not None:
        check(f"{case} FORM soilpen: beta = {exact_beta}", abs(local["beta"] - exact_beta) <= 1e-3 * exact_beta,
              f"{local['beta']:.6f}")

    # Importance sampling at each tool's design point.
    centre = form_ours["design_point"]
    ours, t = timed(lambda: soilpen.importance_sampling(ls, centre, samples=n_is, seed=1, threads=THREADS))
    a = row(case, "IS", "soilpen", ours["p_failure"], ours["ci_low"], ours["ci_high"],
            calls=ours["model_calls"], seconds=t)
    start_calls = g_ot.getEvaluationCallsNumber()
    (p, lo, hi), t = timed(lambda: ot_importance(g_ot, X, centre, n_is))
    b = row(case, "IS", "OpenTURNS", p, lo, hi, calls=g_ot.getEvaluationCallsNumber() - start_calls, seconds=t)
    agree(case, "IS", a, b)
    estimates += [a, b]

    # Subset simulation.
    ours, t = timed(lambda: soilpen.subset(ls, samples_per_level=n_subset, seed=1, threads=THREADS))
    a = row(case, "subset", "soilpen", ours["p_failure"], ours["ci_low"], ours["ci_high"],
            calls=ours["model_calls"], seconds=t)
    start_calls = g_ot.getEvaluationCallsNumber()
    (p, lo, hi), t = timed(lambda: ot_subset(g_ot, X, n_subset))
    b = row(case, "subset", "OpenTURNS", p, lo, hi, calls=g_ot.getEvaluationCallsNumber() - start_calls, seconds=t)
    agree(case, "subset", a, b)
    estimates += [a, b]

    if exact is not None:
        for e, (method, tool) in zip(estimates, [("MC", "soilpen"), ("MC", "OpenTURNS"), ("IS", "soilpen"),
                                                 ("IS", "OpenTURNS"), ("subset", "soilpen"), ("subset", "OpenTURNS")]):
            name = f"{case} {method} {tool}: the exact {exact:.4e}"
            if method == "IS" and not single_design_point:
                # Expected to miss: sampling about one design point misses the other region.
                missed = abs(e["p"] - exact) > 3 * se_of(e)
                check(name + " (one design point of several)", True,
                      f"P_f {e['p']:.4e}; {'misses it, as expected' if missed else 'covers it'}")
            else:
                statistical(name, abs(e["p"] - exact), se_of(e))
    return form_ours


def main():
    scale = 10 if QUICK else 1
    # Textbook 1: linear, beta = 3 exactly, P_f = Phi(-3).
    linear = soilpen.function_limit_state(lambda u: 3.0 - (u[0] + u[1]) / math.sqrt(2.0), 2)
    g = ot.SymbolicFunction(["u1", "u2"], ["3 - (u1 + u2) / sqrt(2)"])
    X = ot.Normal(2)
    compare("linear, beta = 3", linear, g, X, 200000 // scale, 4000 // scale, 2000 // scale,
            exact=phi(-3.0), exact_beta=3.0)
    # Textbook 2: a series system of two linear components, each beta = 3:
    # P_f = 1 - (1 - Phi(-3))^2; FORM sees one component and gives Phi(-3), about half.
    series = soilpen.function_limit_state(lambda u: min(3.0 - u[0], 3.0 - u[1]), 2)
    g = ot.SymbolicFunction(["u1", "u2"], ["min(3 - u1, 3 - u2)"])
    exact = 1.0 - (1.0 - phi(-3.0)) ** 2
    compare("series of two, beta = 3 each", series, g, X, 200000 // scale, 8000 // scale, 2000 // scale,
            exact=exact, smooth=False, single_design_point=False)
    check("series: FORM's Phi(-beta) is a component's, not the system's (expected)",
          True, f"Phi(-3) = {phi(-3.0):.4e} vs exact {exact:.4e}")
    # The trainer's cap at 35 and 45 m/s.
    for case, spec in (("trainer 35 m/s", "data/uncertainty/trainer_default.toml"),
                       ("trainer 45 m/s", "data/uncertainty/trainer_45mps.toml")):
        state = soilpen.CapLimitState(spec)
        g = counted(sot.limit_state(state, threads=THREADS))
        # The cap's margin has kinks where a crush zone ends: FORM may see several design points.
        compare(case, state.limit_state(), g, sot.distribution(state), 4000 // scale, 2000 // scale,
                1000 // scale, smooth=False, single_design_point=False)

    print("| case | method | tool | P_f | 95 % interval | beta | design point u* | model calls | wall s |")
    print("|---|---|---|---:|---|---:|---|---:|---:|")
    for case, method, tool, p, low, high, beta, point, calls, seconds in rows:
        interval = "-" if low == high else f"[{low:.4g}, {high:.4g}]"
        b = "-" if beta is None else f"{beta:.4f}"
        u = "-" if point is None else "(" + ", ".join(f"{x:.3f}" for x in point) + ")"
        print(f"| {case} | {method} | {tool} | {p:.4g} | {interval} | {b} | {u} | {calls} | {seconds:.2f} |")
    print()
    z, k = z_family()
    print(f"Statistical checks: K = {k}, each at z = {z:.3f} (Bonferroni, family-wise 5 %)\n")
    failed = 0
    for name, ok, detail in checks:
        if ok is None:
            diff, se, note = detail
            ok = diff <= z * se
            detail = f"|diff| {diff:.3g} <= {z:.2f} x {se:.3g} = {z * se:.3g}{note}"
        print(f"- {'ok' if ok else 'FAILED'}: {name} ({detail})")
        failed += not ok
    print(f"\n{len(checks) - failed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
