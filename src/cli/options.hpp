// The command line's shared pieces: what a subcommand's run gets besides its own options (the
// command line as typed, the output stream), the options several subcommands share (--soil,
// --imitator, --format), defined once, and the list of a group's subcommand names, taken from
// what is registered so that messages cannot drift from it.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <iosfwd>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

namespace soilpen::cli {

/// What every subcommand's run needs besides its options. It outlives the parse: the
/// subcommands' callbacks hold a reference to it.
struct Invocation {
  std::string command_line;  ///< as typed, for provenance (records, CSV headers, plots)
  std::ostream& out;         ///< results (stdout)
};

/// The command line as typed, for provenance; arguments with shell-special characters quoted.
std::string command_line(int argc, const char* const* argv);

/// The check every integer option gets: digits only (no sign, fraction or exponent), within
/// [0, max] (max: the largest value of the option's type). CLI11 runs a check on each item of
/// a list and before the conversion, which would wrap "-5" round to 2^64 - 5 in an unsigned
/// integer and clamp 2^64 to 2^64 - 1. The message names the option (CLI11 prefixes it) and
/// what was expected; the run exits 2.
CLI::Validator whole_number(std::uint64_t max);
/// The check every floating-point option gets: a number, finite (no nan, no inf: NaN is the
/// "not given" of several options, so it must not be accepted as given).
CLI::Validator finite_number();
/// For a count where zero (or a very large value) means nothing or cannot run: within
/// [min, max]. Added to the option on top of whole_number.
CLI::Validator count_in(std::uint64_t min, std::uint64_t max);

namespace detail {
template <typename T>
struct element {
  using type = T;
};
template <typename T>
struct element<std::vector<T>> {
  using type = T;
};
}  // namespace detail

/// CLI::App::add_option with the check of the option's type: whole_number for an integer,
/// finite_number for a floating-point number (or a list of them); other types as they are.
/// Every option of the command line is added through it, so no numeric option is without.
template <typename T>
CLI::Option* add_option(CLI::App& app, const std::string& name, T& value, const std::string& help) {
  CLI::Option* option = app.add_option(name, value, help);
  using E = typename detail::element<T>::type;
  if constexpr (std::is_integral_v<E> && !std::is_same_v<E, bool>) {
    option->check(whole_number(static_cast<std::uint64_t>(std::numeric_limits<E>::max())));
  } else if constexpr (std::is_floating_point_v<E>) {
    option->check(finite_number());
  }
  return option;
}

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
