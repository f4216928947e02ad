"""OpenTURNS interop: a reliability spec's random inputs and limit state as OpenTURNS objects.

    import openturns as ot
    import soilpen.openturns as sot
    spec = "data/uncertainty/trainer_default.toml"
    g = sot.limit_state(spec)          # ot.Function of the physical random inputs
    X = sot.distribution(spec)         # their joint distribution (independent copula)
    event = ot.ThresholdEvent(ot.CompositeRandomVector(g, ot.RandomVector(X)), ot.Less(), 0.0)

g = E_cap - threshold is soilpen's cap limit state (failure: g < 0, the cap does not
initiate), evaluated by the C++ model on batches of points (`_exec_sample`, threads).
The inputs are the spec's random inputs in its order (CapLimitState.inputs), in the spec's
units; the spec states no dependence between them, so the copula is the independent one.
"""
import numpy as np
import openturns as ot

from ._soilpen import CapLimitState


def _marginal(item):
    """One input's distribution as OpenTURNS parametrises it (same parameters as the spec)."""
    kind = item["distribution"]
    if kind == "normal":
        return ot.Normal(item["mean"], item["sd"])
    if kind == "lognormal":
        # The spec gives the mean and sd of the variable itself, not of its logarithm.
        return ot.LogNormalMuSigma(item["mean"], item["sd"], 0.0).getDistribution()
    if kind == "uniform":
        return ot.Uniform(item["lower"], item["upper"])
    if kind == "truncated_normal":
        return ot.TruncatedNormal(item["mean"], item["sd"], item["lower"], item["upper"])
    if kind == "weibull":
        # F = 1 - exp(-(x/scale)^shape) on x >= 0: WeibullMin(beta=scale, alpha=shape, gamma=0).
        return ot.WeibullMin(item["scale"], item["shape"], 0.0)
    raise ValueError(f"unknown distribution {kind!r}")


def _limit_state(spec):
    return spec if isinstance(spec, CapLimitState) else CapLimitState(str(spec))


def distribution(spec):
    """The spec's random inputs as an OpenTURNS joint distribution (independent copula)."""
    state = _limit_state(spec)
    marginals = []
    for item in state.inputs:
        marginal = _marginal(item)
        marginal.setDescription([item["name"]])
        marginals.append(marginal)
    joint_type = getattr(ot, "JointDistribution", None) or ot.ComposedDistribution
    joint = joint_type(marginals)
    joint.setDescription([item["name"] for item in state.inputs])
    return joint


class _CapFunction(ot.OpenTURNSPythonFunction):
    def __init__(self, state, threads):
        names = [item["name"] for item in state.inputs]
        super().__init__(len(names), 1)
        self.setInputDescription(names)
        self.setOutputDescription(["margin_J"])
        self._state = state
        self._threads = threads

    def _exec(self, x):
        return [float(self._state.at_x(np.asarray([x], dtype=float), threads=1)[0])]

    def _exec_sample(self, xs):
        values = self._state.at_x(np.asarray(xs, dtype=float), threads=self._threads)
        return values.reshape(-1, 1)


def limit_state(spec, threads=2):
    """g(x) = E_cap - threshold of the spec as an ot.Function of its physical random inputs."""
    return ot.Function(_CapFunction(_limit_state(spec), threads))
