// `soilpen law`: the resistance law of a soil and how it was derived.
#pragma once

#include <iosfwd>
#include <string>

#include "common.hpp"
#include "options.hpp"

namespace CLI {
class App;
}

namespace soilpen::cli {

struct LawArgs {
  std::string soil_file;  ///< empty: default soil
  Format format = Format::text;
};

/// `soilpen law`: the resistance law of a soil and how it was derived, printed to `out`.
void run_law(const LawArgs& args, std::ostream& out);

/// Registers `law` on `app`; its callback runs it on `invocation.out`.
void add_law(CLI::App& app, const Invocation& invocation);

}  // namespace soilpen::cli
