// The `soilpen` Python module (pybind11): the inputs, the forward model, the commands and the
// reliability engine of the C++ library, returning plain Python objects and NumPy arrays.
// Errors map to Python exceptions: soilpen.InputError (a ValueError, with .file, .line,
// .key and .expected) for bad input, soilpen.NumericalError (a RuntimeError) for a solver
// failure or a violated invariant. Long computations release the GIL; a Python limit state
// takes it back for each evaluation.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <mutex>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "soilpen/body/imitator.hpp"
#include "soilpen/errors.hpp"
#include "soilpen/fitting/fit.hpp"
#include "soilpen/fitting/observations.hpp"
#include "soilpen/flight/ballistics.hpp"
#include "soilpen/flight/table.hpp"
#include "soilpen/flight/table_record.hpp"
#include "soilpen/penetration/result_json.hpp"
#include "soilpen/penetration/trajectory.hpp"
#include "soilpen/reliability/reliability.hpp"
#include "soilpen/reliability/uncertainty.hpp"
#include "soilpen/soil/soil.hpp"
#include "soilpen/soil/soil_law.hpp"

namespace py = pybind11;
using soilpen::InputError;
using soilpen::NumericalError;

namespace {

// ---- inputs ---------------------------------------------------------------------------

/// A soil as read, with the file it came from (for the records).
struct PySoil {
  soilpen::Soil soil;
  std::string file;
};

struct PyImitator {
  soilpen::Imitator imitator;
  std::string file;
};

/// A resistance law: derived from a soil (or its [resistance] override), or given.
struct PyLaw {
  soilpen::SoilLaw soil_law;
  std::string soil_file;  ///< "" for a law given by its constants
};

PyLaw law_of(const PySoil& soil) {
  PyLaw law;
  {
    py::gil_scoped_release release;
    law.soil_law = soilpen::derive_soil_law(soil.soil);
  }
  law.soil_file = soil.file;
  return law;
}

/// A JSON value as the Python object json.loads would give (doubles round-trip exactly).
template <class Json>
py::object to_python(const Json& value) {
  // Imported on each call (a dictionary look-up once loaded): a static py::object would be
  // released after the interpreter has finalised.
  return py::module_::import("json").attr("loads")(value.dump());
}

// ---- the forward model ----------------------------------------------------------------

struct SolveSettings {
  double stop_velocity_mps = 2.5;
  double t_max_s = 0.020;
  bool cap = true;
};

soilpen::TrajectoryOptions trajectory_options(const SolveSettings& s) {
  if (!std::isfinite(s.stop_velocity_mps) || s.stop_velocity_mps < 0) {
    throw std::invalid_argument("stop_velocity: expected a finite stop velocity >= 0 m/s");
  }
  if (!std::isfinite(s.t_max_s) || !(s.t_max_s > 0)) {
    throw std::invalid_argument("t_max: expected a finite time limit > 0 s");
  }
  soilpen::TrajectoryOptions options;
  options.stop_velocity_mps = s.stop_velocity_mps;
  options.t_max_s = s.t_max_s;
  options.use_cap = s.cap;
  return options;
}

soilpen::ImpactConditions impact_of(double velocity_mps, double angle_deg) {
  if (!std::isfinite(velocity_mps) || !(velocity_mps > 0)) {
    throw std::invalid_argument("velocity: expected a finite impact velocity > 0 m/s");
  }
  if (!std::isfinite(angle_deg) || !(angle_deg > 0) || !(angle_deg <= 90)) {
    throw std::invalid_argument(
        "angle: expected a finite impact angle to the horizontal in (0, 90] degrees");
  }
  soilpen::ImpactConditions impact;
  impact.velocity_mps = velocity_mps;
  impact.angle_deg = angle_deg;
  return impact;
}

/// Runs body(i) for i in [0, count) on `threads` threads (dynamic chunks); the first
/// exception is rethrown after every thread has stopped.
template <typename Body>
void parallel_for(std::size_t count, int threads, const Body& body) {
  if (threads < 1) throw std::invalid_argument("threads: expected a whole number >= 1");
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  const auto work = [&]() {
    while (!failed.load(std::memory_order_relaxed)) {
      const std::size_t i = next.fetch_add(1, std::memory_order_relaxed);
      if (i >= count) return;
      try {
        body(i);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        failed = true;
      }
    }
  };
  const int n = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(threads), count));
  std::vector<std::thread> pool;
  for (int t = 1; t < n; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

class PyModel {
 public:
  PyModel(const PyImitator& imitator, const PyLaw& law)
      : imitator_(imitator), law_(law), model_(imitator.imitator, law.soil_law.law) {}

  py::object solve(double velocity_mps, double angle_deg, const SolveSettings& settings) const {
    const soilpen::TrajectoryOptions options = trajectory_options(settings);
    const soilpen::ImpactConditions impact = impact_of(velocity_mps, angle_deg);
    soilpen::TrajectoryResult result;
    {
      py::gil_scoped_release release;
      result = model_.solve(impact, options);
    }
    nlohmann::ordered_json record = soilpen::simulate_record(
        result, options, soilpen::law_record(law_.soil_law), law_.soil_file, imitator_.file);
    require_finite(record, "result");
    return to_python(record);
  }

  /// Final vertical depths (m) at every (velocity, angle) pair of two broadcastable arrays.
  py::array_t<double> depths(py::array_t<double, py::array::forcecast> velocities,
                             py::array_t<double, py::array::forcecast> angles,
                             const SolveSettings& settings, int threads) const {
    const soilpen::TrajectoryOptions options = trajectory_options(settings);
    py::object broadcast = py::module_::import("numpy").attr("broadcast_arrays");
    py::tuple pair = broadcast(velocities, angles);
    py::array_t<double> v = py::array_t<double, py::array::c_style | py::array::forcecast>(pair[0]);
    py::array_t<double> a = py::array_t<double, py::array::c_style | py::array::forcecast>(pair[1]);
    std::vector<py::ssize_t> shape(v.shape(), v.shape() + v.ndim());
    py::array_t<double> out(shape);
    const std::size_t n = static_cast<std::size_t>(v.size());
    const double* vp = v.data();
    const double* ap = a.data();
    double* op = out.mutable_data();
    {
      py::gil_scoped_release release;
      parallel_for(n, threads, [&](std::size_t i) {
        op[i] = model_.solve(impact_of(vp[i], ap[i]), options).depth_m;
      });
    }
    return out;
  }

  std::vector<double> cxx_depths(const std::vector<double>& v, const std::vector<double>& a) const {
    py::gil_scoped_release release;
    soilpen::TrajectoryOptions options;
    options.use_cap = false;
    std::vector<double> out(v.size());
    for (std::size_t i = 0; i < v.size(); ++i)
      out[i] = model_.solve(impact_of(v[i], a[i]), options).depth_m;
    return out;
  }

 private:
  static void require_finite(const nlohmann::ordered_json& value, const std::string& where) {
    if (value.is_number_float() && !std::isfinite(value.get<double>())) {
      throw NumericalError(where + ": a value is not finite");
    }
    if (value.is_structured()) {
      for (const auto& item : value.items()) require_finite(item.value(), where + "." + item.key());
    }
  }

  PyImitator imitator_;
  PyLaw law_;
  soilpen::PenetrationModel model_;
};

// ---- commands -------------------------------------------------------------------------

py::list table(const std::string& charges_file, const std::vector<double>& angles_deg,
               const std::vector<PySoil>& soils, const PyImitator& imitator, bool cap,
               double target_height_m) {
  const std::vector<soilpen::Charge> charges = soilpen::read_charges(charges_file);
  soilpen::TableOptions options;
  options.firing_angles_deg = angles_deg;
  options.target_height_m = target_height_m;
  options.trajectory.use_cap = cap;
  std::vector<soilpen::Soil> soil_list;
  for (const PySoil& s : soils) soil_list.push_back(s.soil);
  std::vector<soilpen::TableRow> rows;
  {
    py::gil_scoped_release release;
    rows = soilpen::charge_angle_table(soil_list, imitator.imitator, charges, options);
  }
  py::list out;
  for (const soilpen::TableRow& r : rows) out.append(to_python(soilpen::table_record(r)));
  return out;
}

py::dict fit_penetration(const std::string& observations_file, const PyImitator& imitator,
                         const PyLaw& law, const std::vector<std::string>& free_constants,
                         int threads, unsigned seed) {
  const soilpen::ObservationSet observations = soilpen::read_observations(observations_file);
  soilpen::ForwardSetup setup{imitator.imitator, law.soil_law.law, {}, threads};
  setup.trajectory.use_cap = false;
  std::vector<soilpen::FreeConstant> constants;
  for (const std::string& name : free_constants) {
    constants.push_back(soilpen::default_free_constant(name, setup.law, setup.imitator));
  }
  soilpen::LeastSquaresOptions options;
  options.optimizer.seed = seed;
  soilpen::LeastSquaresReport report;
  {
    py::gil_scoped_release release;
    const soilpen::LeastSquaresProblem problem =
        soilpen::penetration_problem(setup, observations, constants);
    report = soilpen::fit_least_squares(problem, options);
  }
  py::dict out;
  py::dict fitted;
  for (const soilpen::FittedConstant& c : report.constants) {
    py::dict d;
    d["value"] = c.value;
    d["standard_error"] = c.standard_error;
    d["ci_low"] = c.ci_low;
    d["ci_high"] = c.ci_high;
    d["at_bound"] = c.at_bound;
    fitted[py::str(c.name)] = d;
  }
  out["constants"] = fitted;
  out["chi2"] = report.chi2;
  out["rmse_m"] = report.rmse;
  out["n"] = report.n;
  out["identifiable"] = report.identifiable;
  out["correlation"] = report.correlation;
  out["residuals_m"] = report.residuals;
  out["evaluations"] = report.optimization.evaluations;
  return out;
}

// ---- reliability ----------------------------------------------------------------------

/// A limit state g(u) of the standard-normal vector: either a spec's cap limit state (C++,
/// thread-safe) or a Python callable (evaluated under the GIL).
struct LimitState {
  int dimension = 0;
  soilpen::LimitStateFunction g;
};

LimitState python_limit_state(py::function f, int dimension) {
  if (dimension < 1) throw std::invalid_argument("dimension: expected a whole number >= 1");
  LimitState state;
  state.dimension = dimension;
  auto shared = std::make_shared<py::function>(std::move(f));
  state.g = [shared](std::span<const double> u) {
    py::gil_scoped_acquire acquire;
    py::array_t<double> x(static_cast<py::ssize_t>(u.size()));
    std::copy(u.begin(), u.end(), x.mutable_data());
    const double value = (*shared)(x).cast<double>();
    if (!std::isfinite(value)) throw NumericalError("the limit state returned a non-finite value");
    return value;
  };
  return state;
}

class PyCapLimitState {
 public:
  explicit PyCapLimitState(const std::string& spec_file)
      : spec_(soilpen::read_uncertainty_spec(spec_file)), limit_state_(make(spec_)) {}

  int dimension() const { return limit_state_->dimension(); }
  const soilpen::UncertaintySpec& spec() const { return spec_; }

  LimitState as_limit_state() const {
    LimitState state;
    state.dimension = dimension();
    auto ls = limit_state_;
    state.g = [ls](std::span<const double> u) { return (*ls)(u); };
    return state;
  }

  /// g at standard-normal points, one row each.
  py::array_t<double> at_u(py::array_t<double, py::array::c_style | py::array::forcecast> u,
                           int threads) const {
    return batch(u, threads, [this](std::span<const double> row) { return (*limit_state_)(row); });
  }

  /// g at physical points of the random inputs (in the spec's units and order), one row each.
  py::array_t<double> at_x(py::array_t<double, py::array::c_style | py::array::forcecast> x,
                           int threads) const {
    return batch(x, threads, [this](std::span<const double> row) {
      // The inputs at u = 0 (the non-random ones at nominal), the random ones replaced.
      const std::vector<double> zero(static_cast<std::size_t>(dimension()), 0.0);
      soilpen::PhysicalInputs inputs = limit_state_->physical(zero);
      for (int j = 0; j < dimension(); ++j)
        inputs[spec_.inputs[static_cast<std::size_t>(j)].name] = row[static_cast<std::size_t>(j)];
      return limit_state_->margin(inputs);
    });
  }

 private:
  static std::shared_ptr<const soilpen::CapLimitState> make(const soilpen::UncertaintySpec& spec) {
    py::gil_scoped_release release;
    return std::make_shared<const soilpen::CapLimitState>(spec);
  }

  template <typename F>
  py::array_t<double> batch(
      const py::array_t<double, py::array::c_style | py::array::forcecast>& points, int threads,
      const F& f) const {
    if (points.ndim() != 2 || points.shape(1) != dimension()) {
      throw std::invalid_argument("points: expected a 2-D array with " +
                                  std::to_string(dimension()) + " columns");
    }
    const std::size_t n = static_cast<std::size_t>(points.shape(0));
    const std::size_t d = static_cast<std::size_t>(dimension());
    py::array_t<double> out(static_cast<py::ssize_t>(n));
    const double* p = points.data();
    double* o = out.mutable_data();
    {
      py::gil_scoped_release release;
      parallel_for(n, threads,
                   [&](std::size_t i) { o[i] = f(std::span<const double>(p + i * d, d)); });
    }
    return out;
  }

  soilpen::UncertaintySpec spec_;
  std::shared_ptr<const soilpen::CapLimitState> limit_state_;
};

py::list failures_list(const std::vector<soilpen::SolverFailure>& failures) {
  py::list out;
  for (const auto& f : failures) out.append(py::make_tuple(f.index, f.u, f.message));
  return out;
}

/// The keys every sampling method's result shares, in one order.
template <class Result>
py::dict estimate_dict(const char* method, const Result& r,
                       const std::vector<soilpen::SolverFailure>& failures) {
  py::dict out;
  out["method"] = method;
  out["p_failure"] = r.p_failure;
  out["ci_low"] = r.ci_low;
  out["ci_high"] = r.ci_high;
  out["cov"] = r.cov;
  out["model_calls"] = r.model_calls;
  out["solver_failures"] = failures_list(failures);
  return out;
}

py::dict monte_carlo(const LimitState& ls, std::uint64_t samples, std::uint64_t seed, int threads,
                     double confidence) {
  soilpen::MonteCarloOptions options;
  options.max_samples = samples;
  options.seed = seed;
  options.confidence = confidence;
  if (samples < 1) throw std::invalid_argument("samples: expected a whole number >= 1");
  soilpen::MonteCarloResult r;
  {
    py::gil_scoped_release release;
    const soilpen::ThreadEvaluator evaluator(threads);
    r = soilpen::crude_monte_carlo(ls.dimension, ls.g, evaluator, options);
  }
  py::dict out = estimate_dict("mc", r, r.state.solver_failures);
  out["samples"] = r.state.samples;
  out["failures"] = r.state.failures;
  return out;
}

py::dict form_result_dict(const soilpen::FormResult& r) {
  py::dict out;
  out["beta"] = r.beta;
  out["p_failure"] = r.p_failure;
  out["design_point"] = r.design_point;
  out["alpha"] = r.alpha;
  out["g_at_origin"] = r.g_at_origin;
  out["g_at_design_point"] = r.g_at_design_point;
  out["iterations"] = r.iterations;
  out["converged"] = r.converged;
  out["model_calls"] = r.model_calls;
  return out;
}

/// HL-RF, then (unless `local`) the search for a nearer failure point.
py::dict form(const LimitState& ls, int threads, bool local, std::uint64_t seed) {
  soilpen::FormResult result;
  std::uint64_t calls = 0;
  bool moved = false;
  {
    py::gil_scoped_release release;
    const soilpen::ThreadEvaluator evaluator(threads);
    result = soilpen::form(ls.dimension, ls.g, evaluator);
    calls = result.model_calls;
    if (!local) {
      soilpen::DesignPointSearchOptions search_options;
      search_options.seed = seed;
      const soilpen::DesignPointSearch search =
          soilpen::search_design_point(ls.dimension, ls.g, evaluator, result, search_options);
      moved = search.moved;
      calls += search.model_calls;
      result = search.result;
    }
  }
  py::dict out = form_result_dict(result);
  out["method"] = "form";
  out["moved_by_search"] = moved;
  out["model_calls"] = calls;
  return out;
}

py::dict importance_sampling(const LimitState& ls, std::vector<double> centre,
                             std::uint64_t samples, std::uint64_t seed, int threads) {
  if (static_cast<int>(centre.size()) != ls.dimension) {
    throw std::invalid_argument("centre: expected one coordinate per dimension");
  }
  if (samples < 1) throw std::invalid_argument("samples: expected a whole number >= 1");
  soilpen::ImportanceOptions options;
  options.max_samples = samples;
  options.seed = seed;
  soilpen::ImportanceResult r;
  {
    py::gil_scoped_release release;
    const soilpen::ThreadEvaluator evaluator(threads);
    r = soilpen::importance_sampling(ls.dimension, ls.g, evaluator, centre, options);
  }
  py::dict out = estimate_dict("is", r, r.state.solver_failures);
  out["samples"] = r.state.samples;
  return out;
}

py::dict subset(const LimitState& ls, std::uint64_t samples_per_level, double p0,
                std::uint64_t seed, int threads) {
  if (samples_per_level < 1) {
    throw std::invalid_argument("samples_per_level: expected a whole number >= 1");
  }
  soilpen::SubsetOptions options;
  options.samples_per_level = samples_per_level;
  options.p0 = p0;
  options.seed = seed;
  soilpen::SubsetResult r;
  {
    py::gil_scoped_release release;
    const soilpen::ThreadEvaluator evaluator(threads);
    r = soilpen::subset_simulation(ls.dimension, ls.g, evaluator, options);
  }
  py::dict out = estimate_dict("subset", r, r.solver_failures);
  out["levels"] = r.levels.size();
  out["reached_failure_domain"] = r.reached_failure_domain;
  return out;
}

py::list spec_inputs(const soilpen::UncertaintySpec& spec) {
  py::list out;
  for (const soilpen::RandomInput& input : spec.inputs) {
    const soilpen::Distribution& d = input.distribution;
    py::dict item;
    item["name"] = soilpen::to_string(input.name);
    item["distribution"] = soilpen::to_string(d.kind);
    switch (d.kind) {
      case soilpen::DistributionKind::normal:
      case soilpen::DistributionKind::lognormal:
        item["mean"] = d.mean;
        item["sd"] = d.sd;
        break;
      case soilpen::DistributionKind::uniform:
        item["lower"] = d.lower;
        item["upper"] = d.upper;
        break;
      case soilpen::DistributionKind::truncated_normal:
        item["mean"] = d.mean;
        item["sd"] = d.sd;
        item["lower"] = d.lower;
        item["upper"] = d.upper;
        break;
      case soilpen::DistributionKind::weibull:
        item["scale"] = d.scale;
        item["shape"] = d.shape;
        break;
    }
    out.append(item);
  }
  return out;
}

void register_errors(py::module_& m) {
  static py::exception<InputError> input_error(m, "InputError", PyExc_ValueError);
  static py::exception<NumericalError> numerical_error(m, "NumericalError", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      py::object type = py::reinterpret_borrow<py::object>(input_error.ptr());
      py::object error = type(e.what());
      error.attr("file") = e.file();
      error.attr("line") = e.line();
      error.attr("key") = e.key();
      error.attr("expected") = e.expected();
      PyErr_SetObject(input_error.ptr(), error.ptr());
    } catch (const NumericalError& e) {
      PyErr_SetString(numerical_error.ptr(), e.what());
    }
  });
}

}  // namespace

PYBIND11_MODULE(_soilpen, m) {
  m.doc() = "soilpen: penetration of a mine imitator into soft soil, its cap and reliability";
  m.attr("__version__") = SOILPEN_VERSION;
  register_errors(m);

  py::class_<PySoil>(m, "Soil", "A soil read from its TOML file (Mat 14 constants, hydrostat)")
      .def_static(
          "from_file",
          [](const std::string& path) {
            return PySoil{soilpen::read_soil(path), path};
          },
          py::arg("path"))
      .def_property_readonly("name", [](const PySoil& s) { return s.soil.name; })
      .def_property_readonly("file", [](const PySoil& s) { return s.file; })
      .def_property_readonly("density_kg_m3",
                             [](const PySoil& s) { return s.soil.mat14.density_kg_m3; })
      .def("law", &law_of, "The resistance law: derived, or the file's [resistance] override")
      .def("__repr__", [](const PySoil& s) {
        return "<soilpen.Soil '" + s.soil.name + "' from " + s.file + ">";
      });

  py::class_<PyImitator>(m, "Imitator",
                         "An imitator read from its TOML file (body, nose, cap, drag)")
      .def_static(
          "from_file",
          [](const std::string& path) {
            return PyImitator{soilpen::read_imitator(path), path};
          },
          py::arg("path"))
      .def_property_readonly("name", [](const PyImitator& i) { return i.imitator.name; })
      .def_property_readonly("file", [](const PyImitator& i) { return i.file; })
      .def_property_readonly("mass_kg", [](const PyImitator& i) { return i.imitator.mass_kg; })
      .def_property_readonly("diameter_m",
                             [](const PyImitator& i) { return i.imitator.diameter_m; })
      .def_property_readonly("has_cap",
                             [](const PyImitator& i) { return i.imitator.cap.has_value(); })
      .def("__repr__", [](const PyImitator& i) {
        return "<soilpen.Imitator '" + i.imitator.name + "' from " + i.file + ">";
      });

  py::class_<PyLaw>(m, "Law", "Resistance law sigma_n = R + B rho vn^2 + C vn")
      .def(py::init([](double static_Pa, double inertial_B, double linear_Pa_s_per_m,
                       double density_kg_m3) {
             PyLaw law;
             law.soil_law.law.static_Pa = static_Pa;
             law.soil_law.law.inertial_B = inertial_B;
             law.soil_law.law.linear_Pa_s_per_m = linear_Pa_s_per_m;
             law.soil_law.law.density_kg_m3 = density_kg_m3;
             law.soil_law.from_override = true;
             if (!law.soil_law.law.valid())
               throw std::invalid_argument(
                   "Law: expected finite constants R >= 0, B > 0, C >= 0, rho > 0");
             return law;
           }),
           py::arg("static_Pa"), py::arg("inertial_B"), py::arg("linear_Pa_s_per_m") = 0.0,
           py::arg("density_kg_m3"))
      .def_property_readonly("static_Pa", [](const PyLaw& l) { return l.soil_law.law.static_Pa; })
      .def_property_readonly("inertial_B", [](const PyLaw& l) { return l.soil_law.law.inertial_B; })
      .def_property_readonly("linear_Pa_s_per_m",
                             [](const PyLaw& l) { return l.soil_law.law.linear_Pa_s_per_m; })
      .def_property_readonly("density_kg_m3",
                             [](const PyLaw& l) { return l.soil_law.law.density_kg_m3; })
      .def_property_readonly(
          "source",
          [](const PyLaw& l) { return l.soil_law.from_override ? "override" : "derived"; })
      .def("as_dict", [](const PyLaw& l) { return to_python(soilpen::law_record(l.soil_law)); });
  m.def("law", &law_of, py::arg("soil"), "The resistance law of a soil (derived, or its override)");

  py::class_<PyModel>(m, "Model", "The 1-D forward model of an imitator in a soil law")
      .def(py::init<const PyImitator&, const PyLaw&>(), py::arg("imitator"), py::arg("law"))
      .def(
          "solve",
          [](const PyModel& model, double velocity, double angle, double stop_velocity,
             double t_max, bool cap) {
            return model.solve(velocity, angle, SolveSettings{stop_velocity, t_max, cap});
          },
          py::arg("velocity"), py::arg("angle"), py::kw_only(), py::arg("stop_velocity") = 2.5,
          py::arg("t_max") = 0.020, py::arg("cap") = true,
          "One impact: the fields of `soilpen simulate --format json`")
      .def(
          "depths",
          [](const PyModel& model, py::array_t<double, py::array::forcecast> v,
             py::array_t<double, py::array::forcecast> a, double stop_velocity, double t_max,
             bool cap, int threads) {
            return model.depths(v, a, SolveSettings{stop_velocity, t_max, cap}, threads);
          },
          py::arg("velocities"), py::arg("angles"), py::kw_only(), py::arg("stop_velocity") = 2.5,
          py::arg("t_max") = 0.020, py::arg("cap") = true, py::arg("threads") = 2,
          "Final vertical depths (m) over broadcast arrays of velocities (m/s) and angles (deg)");

  // For bench/python/bench_depths.py: the same solves as Model.depths(threads=1), looped in
  // C++ over plain vectors, so the benchmark can price the Python path.
  m.def("_cxx_depths", [](const PyModel& model, std::vector<double> v, std::vector<double> a) {
    return model.cxx_depths(v, a);
  });

  m.def("table", &table, py::arg("charges"), py::arg("angles") = std::vector<double>{45, 60, 80},
        py::arg("soils"), py::arg("imitator"), py::kw_only(), py::arg("cap") = true,
        py::arg("target_height_m") = 0.0, "The charge x firing-angle table, one dict per row");
  m.def("fit_penetration", &fit_penetration, py::arg("observations"), py::arg("imitator"),
        py::arg("law"), py::kw_only(),
        py::arg("free") = std::vector<std::string>{"static_Pa", "inertial_B"},
        py::arg("threads") = 2, py::arg("seed") = 20261216u,
        "Least-squares fit of law constants to observed depths (rigid nose)");

  py::class_<LimitState>(m, "LimitState", "A limit state g(u) of a standard-normal vector u")
      .def_readonly("dimension", &LimitState::dimension);
  m.def("function_limit_state", &python_limit_state, py::arg("g"), py::arg("dimension"),
        "A limit state from a Python callable g(u) -> float (failure: g < 0)");

  py::class_<PyCapLimitState>(m, "CapLimitState",
                              "The cap limit state of an uncertainty spec: g = E_cap - threshold")
      .def(py::init<const std::string&>(), py::arg("spec"))
      .def_property_readonly("dimension", &PyCapLimitState::dimension)
      .def_property_readonly("inputs",
                             [](const PyCapLimitState& s) { return spec_inputs(s.spec()); })
      .def_property_readonly("file", [](const PyCapLimitState& s) { return s.spec().file; })
      .def("limit_state", &PyCapLimitState::as_limit_state)
      .def("at_u", &PyCapLimitState::at_u, py::arg("u"), py::kw_only(), py::arg("threads") = 2,
           "g at standard-normal points (one row each)")
      .def("at_x", &PyCapLimitState::at_x, py::arg("x"), py::kw_only(), py::arg("threads") = 2,
           "g at physical values of the random inputs (one row each, the spec's order and units)");

  m.def("monte_carlo", &monte_carlo, py::arg("limit_state"), py::kw_only(),
        py::arg("samples") = 10000, py::arg("seed") = 1, py::arg("threads") = 1,
        py::arg("confidence") = 0.95, "Crude Monte Carlo with the Clopper-Pearson interval");
  m.def("form", &form, py::arg("limit_state"), py::kw_only(), py::arg("threads") = 1,
        py::arg("local") = false, py::arg("seed") = 1,
        "FORM (HL-RF), then the search for a nearer failure point unless local");
  m.def("importance_sampling", &importance_sampling, py::arg("limit_state"), py::arg("centre"),
        py::kw_only(), py::arg("samples") = 2000, py::arg("seed") = 1, py::arg("threads") = 1,
        "Importance sampling about a centre in u (the design point)");
  m.def("subset", &subset, py::arg("limit_state"), py::kw_only(),
        py::arg("samples_per_level") = 1000, py::arg("p0") = 0.1, py::arg("seed") = 1,
        py::arg("threads") = 1, "Subset simulation");
}
