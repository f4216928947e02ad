// The command line's shared pieces: what a subcommand's run gets besides its own options (the
// command line as typed, the output stream), the options several subcommands share (--soil,
// --imitator, --format), defined once, and the list of a group's subcommand names, taken from
// what is registered so that messages cannot drift from it.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace soilpen::cli {

/// What every subcommand's run needs besides its options. It outlives the parse: the
/// subcommands' callbacks hold a reference to it.
struct Invocation {
  std::string command_line;  ///< as typed, for provenance (records, CSV headers, plots)
  std::ostream& out;         ///< results (stdout)
};

/// The command line as typed, for provenance; arguments with shell-special characters quoted.
std::string command_line(int argc, const char* const* argv);

/// --soil FILE (the default soil when not given).
void add_soil_option(CLI::App& app, std::string& file);
/// --imitator FILE; `what` qualifies the file, e.g. " with a [cap] table".
void add_imitator_option(CLI::App& app, std::string& file, const std::string& what = "");
/// --format, one of `formats`, the bound value's initial value shown as the default.
void add_format_option(CLI::App& app, std::string& format, std::vector<std::string> formats);

/// The names of the subcommands registered on `app`, in order.
std::vector<std::string> subcommand_names(const CLI::App& app);
/// `names` joined as "a, b, c" and, when `last` is not empty, "a, b `last` c".
std::string join_names(const std::vector<std::string>& names, const std::string& last = "");

}  // namespace soilpen::cli
