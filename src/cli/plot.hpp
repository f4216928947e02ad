// `soilpen simulate --plot FILE.svg|png`: the study's comparison figures drawn by gnuplot,
// driven through a pipe. A 2x2 page: contact force on the cap (raw and CFC-filtered) vs
// depth, cap absorbed energy vs depth, velocity vs time and depth vs time, one curve per
// impact velocity. The script is self-contained (the data go inline as named data blocks);
// gnuplot writes to a temporary file in the target folder, renamed on success, so the plot
// is written whole or not at all.
#pragma once

#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include "simulate.hpp"
#include "soilpen/penetration/trajectory.hpp"

namespace soilpen::cli {

enum class PlotFormat { svg, png };

/// The format named by the extension of `file` (.svg or .png, any case); throws
/// std::invalid_argument (exit 2) for any other.
PlotFormat plot_format(const std::string& file);

/// gnuplot found by PATH lookup (an empty PATH entry is the current folder); throws
/// std::invalid_argument (exit 2) "gnuplot not found: install it (tools/setup does)".
std::filesystem::path find_gnuplot();

/// Where a plot goes, checked before any solving: format, gnuplot, an existing folder.
struct PlotTarget {
  std::string file;
  PlotFormat format = PlotFormat::svg;
  std::filesystem::path gnuplot;
};

/// Checks the extension, finds gnuplot and that the folder of `file` exists; throws
/// std::invalid_argument (exit 2) otherwise.
PlotTarget prepare_plot(const std::string& file);

/// What the page says besides the curves.
struct PlotPage {
  std::string title;        ///< page title (imitator, soil, angle)
  std::string no_cap_note;  ///< why there is no cap result, shown when the results have none
  double cfc = 300;         ///< channel frequency class of the filtered force
  std::string command_line;
};

/// The gnuplot script that draws `results` (each with its history) into `output`. The
/// results either all have a cap result or none has: with one, the force panel shows the
/// force on the cap face and the energy panel the cap's absorbed energy (with the initiation
/// threshold); without, the total contact force and an empty energy panel with the note.
/// Throws NumericalError on a non-finite sample and std::invalid_argument on an empty history.
std::string gnuplot_script(const PlotPage& page, const std::vector<TrajectoryResult>& results,
                           PlotFormat format, const std::string& output);

/// Runs gnuplot on the script for `results` and renames its output onto `target.file`.
/// Throws InputError (exit 2) if the folder is not writable, std::runtime_error (exit 1)
/// with gnuplot's messages if gnuplot fails; warnings of a successful run go to `log`.
void write_plot(const PlotTarget& target, const PlotPage& page,
                const std::vector<TrajectoryResult>& results, std::ostream& log);

/// `soilpen diagnose --plot`: one panel per covariate, the depth residuals (observed -
/// predicted) of the baseline and of the extended model against it.
struct ResidualPanel {
  std::string covariate;
  std::vector<double> x, before, after;  ///< residuals in m
};
struct ResidualPage {
  std::string title;
  std::string before_label = "baseline";
  std::string after_label;
  std::string command_line;
  std::vector<ResidualPanel> panels;
};
/// The gnuplot script of a residual page (2 columns of panels). Throws NumericalError on a
/// non-finite value, std::invalid_argument on no panel or ragged panels.
std::string residual_plot_script(const ResidualPage& page, PlotFormat format,
                                 const std::string& output);
/// As write_plot, for a residual page.
void write_residual_plot(const PlotTarget& target, const ResidualPage& page, std::ostream& log);

/// `soilpen simulate` with `--plot`: as run_simulate(args, out), and, when `plot_file` is
/// not empty, records the histories and draws them there. Defined in commands.cpp.
void run_simulate(const SimulateArgs& args, std::ostream& out, const std::string& plot_file);

}  // namespace soilpen::cli
