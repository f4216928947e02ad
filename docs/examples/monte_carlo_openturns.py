"""Crude Monte Carlo of the cap limit state with OpenTURNS, beside soilpen's own.

The spec's random inputs become an OpenTURNS distribution and its limit state an
ot.Function; OpenTURNS draws the samples and soilpen's C++ model evaluates them in batches.
Run: PYTHONPATH=build/python /usr/bin/python3 docs/examples/monte_carlo_openturns.py
"""
import pathlib

import openturns as ot

import soilpen
import soilpen.openturns as sot

spec = str(pathlib.Path(__file__).resolve().parents[2] / "data" / "uncertainty" / "trainer_default.toml")
samples = 1000

g = sot.limit_state(spec)
X = sot.distribution(spec)
event = ot.ThresholdEvent(ot.CompositeRandomVector(g, ot.RandomVector(X)), ot.Less(), 0.0)
ot.RandomGenerator.SetSeed(1)
algo = ot.ProbabilitySimulationAlgorithm(event, ot.MonteCarloExperiment())
algo.setBlockSize(100)
algo.setMaximumOuterSampling(samples // 100)
algo.setMaximumCoefficientOfVariation(0.0)  # run all the samples
algo.run()
result = algo.getResult()
p_ot = result.getProbabilityEstimate()
half = result.getConfidenceLength(0.95) / 2

ours = soilpen.monte_carlo(soilpen.CapLimitState(spec).limit_state(), samples=samples, seed=1, threads=2)
print(f"OpenTURNS  P(no initiation) = {p_ot:.4f} +- {half:.4f} (95 %, {samples} samples)")
print(f"soilpen    P(no initiation) = {ours['p_failure']:.4f} [{ours['ci_low']:.4f}, {ours['ci_high']:.4f}]")
assert 0 < p_ot < 1 and 0 < ours["p_failure"] < 1
