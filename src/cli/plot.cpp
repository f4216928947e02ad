// `soilpen simulate --plot`: builds a self-contained gnuplot script (data inline as named
// data blocks), pipes it into gnuplot started with posix_spawn (its messages go to an
// unnamed temporary file, so a chatty gnuplot cannot block the pipe), and renames the
// output onto the target once gnuplot has exited 0.
#include "plot.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <memory>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "soilpen/errors.hpp"
#include "soilpen/io/io.hpp"

#ifndef SOILPEN_VERSION
#define SOILPEN_VERSION "unknown"
#endif

extern char** environ;

namespace soilpen::cli {

namespace fs = std::filesystem;

namespace {

/// One colour per velocity, the same in every panel (cycled beyond eight).
constexpr const char* kColors[] = {"#0072bd", "#d95319", "#edb120", "#7e2f8e",
                                   "#77ac30", "#4dbeee", "#a2142f", "#000000"};

/// A gnuplot single-quoted string: no escapes inside except '' for a quote; line breaks
/// would end the command, so they become spaces.
std::string gp_string(std::string_view s) {
  std::string q = "'";
  for (const char c : s) {
    if (c == '\'') {
      q += "''";
    } else if (c == '\n' || c == '\r') {
      q += ' ';
    } else {
      q += c;
    }
  }
  return q + "'";
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string velocity_label(double v) {
  return fmt::format("{:g} m/s", v);
}

/// "$v35", "$v45p5"; a repeated velocity gets its index appended.
std::string block_name(double v, std::size_t index, std::vector<std::string>& used) {
  std::string name = fmt::format("v{:g}", v);
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = c == '.' ? 'p' : '_';
  }
  if (std::find(used.begin(), used.end(), name) != used.end()) {
    name += fmt::format("_{}", index + 1);
  }
  used.push_back(name);
  return "$" + name;
}

/// Comma-separated plot items, one per line.
std::string plot_command(const std::vector<std::string>& items) {
  std::string command = "plot ";
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) command += ", \\\n     ";
    command += items[i];
  }
  return command + "\n";
}

/// The encoding, terminal (1200 x 900) and output lines of a script.
std::string terminal_lines(PlotFormat format, const std::string& output) {
  std::string s = "set encoding utf8\n";
  if (format == PlotFormat::svg) {
    s += "set terminal svg size 1200,900 dynamic enhanced font 'Sans,12' background rgb "
         "'white'\n";
  } else {
    s += "if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) {\n"
         "  set terminal pngcairo size 1200,900 enhanced font 'Sans,10' background rgb "
         "'white'\n"
         "} else {\n"
         "  set terminal png size 1200,900 enhanced\n"
         "}\n";
  }
  return s + "set output " + gp_string(output) + "\n\n";
}

struct GnuplotRun {
  int status = -1;  ///< raw waitpid status
  std::string messages;
  bool ok() const { return WIFEXITED(status) && WEXITSTATUS(status) == 0; }
  std::string describe() const {
    if (WIFEXITED(status)) return fmt::format("exit status {}", WEXITSTATUS(status));
    if (WIFSIGNALED(status)) return fmt::format("killed by signal {}", WTERMSIG(status));
    return "did not exit";
  }
};

[[noreturn]] void system_failure(const std::string& what, int error) {
  throw std::runtime_error(fmt::format("{}: {}", what, std::strerror(error)));
}

/// Starts `gnuplot` with the script on its standard input; stdout and stderr go to an
/// unnamed temporary file, read back once it has exited.
GnuplotRun run_gnuplot(const fs::path& gnuplot, const std::string& script) {
  const std::unique_ptr<std::FILE, int (*)(std::FILE*)> log(std::tmpfile(), &std::fclose);
  if (!log) system_failure("could not create a temporary file for gnuplot's messages", errno);
  const int log_fd = ::fileno(log.get());
  ::fcntl(log_fd, F_SETFD, FD_CLOEXEC);

  int pipe_fds[2];
  if (::pipe2(pipe_fds, O_CLOEXEC) != 0) system_failure("could not create a pipe", errno);

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[0], STDIN_FILENO);
  posix_spawn_file_actions_adddup2(&actions, log_fd, STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, log_fd, STDERR_FILENO);
  const std::string exe = gnuplot.string();
  char arg0[] = "gnuplot";
  char* argv[] = {arg0, nullptr};
  pid_t pid = -1;
  const int spawned = ::posix_spawn(&pid, exe.c_str(), &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(pipe_fds[0]);
  if (spawned != 0) {
    ::close(pipe_fds[1]);
    system_failure(fmt::format("could not run gnuplot ({})", exe), spawned);
  }

  // A gnuplot that dies early closes the pipe: that must be EPIPE here, not SIGPIPE.
  struct sigaction ignore {};
  struct sigaction previous {};
  ignore.sa_handler = SIG_IGN;
  sigemptyset(&ignore.sa_mask);
  ::sigaction(SIGPIPE, &ignore, &previous);
  const char* data = script.data();
  std::size_t left = script.size();
  while (left > 0) {
    const ssize_t n = ::write(pipe_fds[1], data, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      break;  // gnuplot went away; its exit status and messages tell why
    }
    data += n;
    left -= static_cast<std::size_t>(n);
  }
  ::close(pipe_fds[1]);
  ::sigaction(SIGPIPE, &previous, nullptr);

  GnuplotRun run;
  while (::waitpid(pid, &run.status, 0) < 0) {
    if (errno != EINTR) system_failure("could not wait for gnuplot", errno);
  }
  if (left > 0 && run.ok()) {
    throw std::runtime_error("gnuplot exited before reading the whole script");
  }
  std::rewind(log.get());
  char buffer[4096];
  std::size_t got = 0;
  while ((got = std::fread(buffer, 1, sizeof buffer, log.get())) > 0) {
    run.messages.append(buffer, got);
  }
  return run;
}

/// gnuplot's messages without blank lines, at most `limit` characters.
std::string tidy(const std::string& messages, std::size_t limit) {
  std::string out;
  std::size_t start = 0;
  while (start < messages.size()) {
    std::size_t end = messages.find('\n', start);
    if (end == std::string::npos) end = messages.size();
    std::string_view line(messages.data() + start, end - start);
    while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back()))) {
      line.remove_suffix(1);
    }
    if (!line.empty()) {
      if (!out.empty()) out += '\n';
      out += line;
    }
    start = end + 1;
  }
  if (out.size() > limit) out = out.substr(0, limit) + " [...]";
  return out;
}

/// Removes a file at the end of the scope unless released.
class RemoveGuard {
 public:
  explicit RemoveGuard(fs::path path) : path_(std::move(path)) {}
  ~RemoveGuard() {
    if (path_.empty()) return;
    std::error_code ignored;
    fs::remove(path_, ignored);
  }
  RemoveGuard(const RemoveGuard&) = delete;
  RemoveGuard& operator=(const RemoveGuard&) = delete;
  void release() { path_.clear(); }

 private:
  fs::path path_;
};

}  // namespace

PlotFormat plot_format(const std::string& file) {
  const std::string extension = lower(fs::path(file).extension().string());
  if (extension == ".svg") return PlotFormat::svg;
  if (extension == ".png") return PlotFormat::png;
  throw std::invalid_argument(
      fmt::format("--plot: expected a file name ending in .svg or .png (the format follows the "
                  "extension), got '{}'",
                  file));
}

fs::path find_gnuplot() {
  const char* env = std::getenv("PATH");
  const std::string path = env != nullptr ? env : "/usr/bin:/bin";
  std::size_t start = 0;
  while (start <= path.size()) {
    std::size_t end = path.find(':', start);
    if (end == std::string::npos) end = path.size();
    const std::string dir = path.substr(start, end - start);
    const fs::path candidate = fs::path(dir.empty() ? "." : dir) / "gnuplot";
    std::error_code ec;
    if (fs::is_regular_file(candidate, ec) && ::access(candidate.c_str(), X_OK) == 0) {
      return fs::absolute(candidate, ec);
    }
    start = end + 1;
  }
  throw std::invalid_argument("gnuplot not found: install it (tools/setup does)");
}

PlotTarget prepare_plot(const std::string& file) {
  PlotTarget target;
  target.file = file;
  target.format = plot_format(file);
  const fs::path folder = fs::path(file).parent_path();
  std::error_code ec;
  if (!folder.empty() && !fs::is_directory(folder, ec)) {
    throw std::invalid_argument(
        fmt::format("--plot: expected a file in an existing folder, got '{}' (no folder '{}')",
                    file, folder.string()));
  }
  target.gnuplot = find_gnuplot();
  return target;
}

std::string gnuplot_script(const PlotPage& page, const std::vector<TrajectoryResult>& results,
                           PlotFormat format, const std::string& output) {
  const bool cap = !results.empty() && results.front().cap.has_value();
  std::string s = fmt::format("# soilpen {}: {}\n", SOILPEN_VERSION,
                              gp_string(page.command_line.empty() ? "plot" : page.command_line));
  s += terminal_lines(format, output);

  // The data: one block per velocity.
  std::vector<std::string> names;
  std::vector<std::string> used;
  double max_depth_mm = 0;
  for (std::size_t i = 0; i < results.size(); ++i) {
    const TrajectoryResult& r = results[i];
    if (r.history.empty()) {
      throw NumericalError(
          fmt::format("no history samples to plot for {}", velocity_label(r.impact_velocity_mps)));
    }
    names.push_back(block_name(r.impact_velocity_mps, i, used));
    s += fmt::format("# {}\n{} << EOD\n", velocity_label(r.impact_velocity_mps), names.back());
    s += cap ? "# depth_mm t_ms velocity_mps cap_force_kN cap_force_filtered_kN cap_energy_J\n"
             : "# depth_mm t_ms velocity_mps force_kN force_filtered_kN\n";
    for (const TrajectorySample& p : r.history) {
      const double force = cap ? p.cap_force_N : p.force_N;
      const double filtered = cap ? p.cap_force_filtered_N : p.force_filtered_N;
      for (const double x : {p.t_s, p.depth_m, p.velocity_mps, force, filtered, p.cap_energy_J}) {
        if (!std::isfinite(x)) {
          throw NumericalError(fmt::format("history sample at t = {} s of {} is not finite", p.t_s,
                                           velocity_label(r.impact_velocity_mps)));
        }
      }
      max_depth_mm = std::max(max_depth_mm, p.depth_m * 1e3);
      s += fmt::format("{:.6g} {:.6g} {:.6g} {:.6g} {:.6g}", p.depth_m * 1e3, p.t_s * 1e3,
                       p.velocity_mps, force * 1e-3, filtered * 1e-3);
      s += cap ? fmt::format(" {:.6g}\n", p.cap_energy_J) : "\n";
    }
    s += "EOD\n\n";
  }

  s += fmt::format("set multiplot layout 2,2 title {} font ',14' noenhanced\n",
                   gp_string(page.title));
  s += "set grid\nset key box opaque samplen 2.5 spacing 1.1\nset xrange [0:*]\n\n";
  const auto color = [](std::size_t i) {
    return fmt::format("lc rgb '{}'", kColors[i % std::size(kColors)]);
  };
  const auto curves = [&](const std::string& columns, const char* style) {
    std::vector<std::string> items;
    for (std::size_t i = 0; i < results.size(); ++i) {
      items.push_back(fmt::format("{} using {} with lines {} {} title {}", names[i], columns, style,
                                  color(i),
                                  gp_string(velocity_label(results[i].impact_velocity_mps))));
    }
    return items;
  };

  // 1: force vs depth, raw solid and filtered dashed in the velocity's colour.
  s += cap ? "set title 'Contact force on the cap vs depth'\n"
           : "set title 'Total contact force vs depth (no cap)'\n";
  s += "set xlabel 'depth (mm)'\nset ylabel 'force (kN)'\nset key top right\n";
  {
    std::vector<std::string> items = curves("1:4", "lw 1.2");
    for (std::size_t i = 0; i < results.size(); ++i) {
      items.push_back(
          fmt::format("{} using 1:5 with lines lw 2 dt 2 {} notitle", names[i], color(i)));
    }
    items.push_back("NaN with lines lw 1.2 lc rgb 'gray30' title 'raw'");
    items.push_back(fmt::format("NaN with lines lw 2 dt 2 lc rgb 'gray30' title {}",
                                gp_string(fmt::format("CFC {:g} filtered", page.cfc))));
    s += plot_command(items);
  }

  // 2: cap energy vs depth (with the initiation threshold), or the note.
  s += "\nset title 'Cap absorbed energy vs depth'\n";
  s += "set xlabel 'depth (mm)'\nset ylabel 'energy (J)'\nset key top right\n";
  if (cap) {
    std::vector<std::string> items = curves("1:6", "lw 1.5");
    const double threshold = results.front().cap->energy_threshold_J;
    // The energies only grow and level off: headroom above them for the legend.
    s += "set offsets 0, 0, graph 0.5, 0\n";
    if (std::isfinite(threshold) && threshold > 0) {
      items.push_back(
          fmt::format("{:.6g} with lines lw 1.5 dt 3 lc rgb 'gray30' title {}", threshold,
                      gp_string(fmt::format("initiation threshold {:.3g} J", threshold))));
    }
    s += plot_command(items);
    s += "set offsets\n";
  } else {
    s += fmt::format(
        "set label 1 {} at graph 0.5, 0.5 center noenhanced\n"
        "set xrange [0:{:.6g}]\nset yrange [0:1]\nset format y ''\n"
        "plot NaN notitle\n"
        "unset label 1\nset xrange [0:*]\nset autoscale y\nset format y\n",
        gp_string(page.no_cap_note.empty() ? "no cap result: cap energy not available"
                                           : page.no_cap_note),
        max_depth_mm > 0 ? max_depth_mm : 1.0);
  }

  // 3: velocity vs time.
  s += "\nset title 'Velocity vs time'\n";
  s += "set xlabel 'time (ms)'\nset ylabel 'velocity (m/s)'\nset key top right\n";
  s += plot_command(curves("2:3", "lw 1.5"));

  // 4: depth vs time.
  s += "\nset title 'Depth vs time'\n";
  s += "set xlabel 'time (ms)'\nset ylabel 'depth (mm)'\nset key bottom right\n";
  s += plot_command(curves("2:1", "lw 1.5"));

  s += "\nunset multiplot\nset output\n";
  return s;
}

namespace {

/// Runs gnuplot on script_for(temporary output), then writes that output to the target with
/// write_file_atomically (whole or not at all; a device or a link is written through, not
/// replaced). The temporary follows its pattern (`<file>.tmp.<pid>` beside the file a link
/// ends at, so a killed run's is removed by the next write), or sits in the temporary folder
/// when the target is not a regular file (a device's folder is not writable).
void write_gnuplot(const PlotTarget& target,
                   const std::function<std::string(const std::string&)>& script_for,
                   std::ostream& log) {
  std::error_code ec;
  const bool stream = written_in_place(target.file);
  const fs::path landing = stream ? fs::path() : resolve_links(target.file);
  const std::string pid = std::to_string(static_cast<long>(::getpid()));
  const fs::path temporary =
      stream ? fs::temp_directory_path() /
                   ("soilpen-plot" + fs::path(target.file).extension().string() + ".tmp." + pid)
             : fs::path(landing.string() + ".tmp." + pid);
  {
    // Created here, so that an unwritable folder is bad input, as for --history.
    std::ofstream probe(temporary, std::ios::binary | std::ios::trunc);
    if (!probe) throw InputError(target.file, 0, "", "a writable file");
  }
  RemoveGuard guard(temporary);
  const std::string script = script_for(temporary.string());
  const GnuplotRun run = run_gnuplot(target.gnuplot, script);
  const std::string messages = tidy(run.messages, 4000);
  if (!run.ok()) {
    throw std::runtime_error(fmt::format("gnuplot ({}) failed with {}{}{}", target.gnuplot.string(),
                                         run.describe(), messages.empty() ? "" : ":\n", messages));
  }
  std::string plot;
  {
    std::ifstream in(temporary, std::ios::binary);
    std::ostringstream bytes;
    bytes << in.rdbuf();
    plot = bytes.str();
  }
  if (plot.empty()) {
    throw std::runtime_error(
        fmt::format("gnuplot ({}) exited 0 but wrote no plot", target.gnuplot.string()));
  }
  fs::remove(temporary, ec);  // before the writer makes its own temporary of the same name
  write_file_atomically(target.file, plot);
  if (!messages.empty()) log << "soilpen: gnuplot: " << messages << "\n";
}

}  // namespace

void write_plot(const PlotTarget& target, const PlotPage& page,
                const std::vector<TrajectoryResult>& results, std::ostream& log) {
  write_gnuplot(
      target,
      [&](const std::string& output) {
        return gnuplot_script(page, results, target.format, output);
      },
      log);
}

namespace {

/// The map's data blocks: $map (velocity angle mean, a blank line after each velocity, as
/// gnuplot's pm3d grid wants) and $shots.
std::string map_data(const MapPanel& m) {
  if (m.velocity.empty() || m.angle.empty() || m.mean.size() != m.velocity.size())
    throw std::invalid_argument("discrepancy map: an empty or ragged grid");
  std::string s = "$map << EOD\n";
  for (std::size_t i = 0; i < m.velocity.size(); ++i) {
    if (m.mean[i].size() != m.angle.size())
      throw std::invalid_argument("discrepancy map: a ragged grid");
    for (std::size_t j = 0; j < m.angle.size(); ++j) {
      if (!std::isfinite(m.mean[i][j])) throw NumericalError("discrepancy map: a non-finite mean");
      s += fmt::format("{:.9g} {:.9g} {:.9g}\n", m.velocity[i], m.angle[j], m.mean[i][j]);
    }
    s += "\n";
  }
  s += "EOD\n$shots << EOD\n";
  for (std::size_t i = 0; i < m.shot_velocity.size(); ++i)
    s += fmt::format("{:.9g} {:.9g}\n", m.shot_velocity[i], m.shot_angle[i]);
  return s + "EOD\n";
}

/// The map panel: a heat map of the mean (diverging palette, symmetric range) with the
/// shots, or the mean against velocity when the grid has one angle.
std::string map_commands(const MapPanel& m) {
  double top = 1e-9;
  for (const auto& row : m.mean)
    for (const double v : row) top = std::max(top, std::abs(v));
  std::string s = fmt::format("set title {} noenhanced\nset xlabel 'impact velocity (m/s)'\n",
                              gp_string(m.title));
  if (m.angle.size() < 2) {
    s += "set ylabel 'GP mean of (observed - predicted) / sigma'\n";
    return s + plot_command({fmt::format(
                   "$map using 1:3 with lines lw 2 lc rgb '{}' title 'GP mean'", kColors[0])});
  }
  s += "set ylabel 'impact angle (deg)'\nunset key\nset view map\n";
  s += "set palette defined (-1 '#2166ac', 0 '#f7f7f7', 1 '#b2182b')\n";
  s += fmt::format("set cbrange [{:.6g}:{:.6g}]\nset cblabel '(observed - predicted) / sigma'\n",
                   -top, top);
  s += "splot $map using 1:2:3 with pm3d, $shots using 1:2:(0) with points pt 7 ps 0.5 lc rgb "
       "'black'\n";
  return s + "unset view\nunset title\n";
}

}  // namespace

std::string residual_plot_script(const ResidualPage& page, PlotFormat format,
                                 const std::string& output) {
  if (page.panels.empty()) throw std::invalid_argument("residual plot: no covariate");
  std::string s = fmt::format("# soilpen {}: {}\n", SOILPEN_VERSION,
                              gp_string(page.command_line.empty() ? "plot" : page.command_line));
  s += terminal_lines(format, output);
  for (std::size_t p = 0; p < page.panels.size(); ++p) {
    const ResidualPanel& panel = page.panels[p];
    if (panel.x.size() != panel.before.size() || panel.x.size() != panel.after.size())
      throw std::invalid_argument("residual plot: panel sizes differ");
    s += fmt::format("$r{} << EOD\n", p);
    for (std::size_t i = 0; i < panel.x.size(); ++i) {
      for (const double v : {panel.x[i], panel.before[i], panel.after[i]}) {
        if (!std::isfinite(v))
          throw NumericalError(
              fmt::format("residual plot: a non-finite value for {}", panel.covariate));
      }
      s += fmt::format("{:.9g} {:.9g} {:.9g}\n", panel.x[i], panel.before[i], panel.after[i]);
    }
    s += "EOD\n";
  }
  if (page.map) s += map_data(*page.map);
  const std::size_t n = page.panels.size();
  const std::size_t cells = n + (page.map ? 1 : 0);
  const std::size_t columns = cells <= 1 ? 1 : 2;
  const std::size_t rows = (cells + columns - 1) / columns;
  // noenhanced: names such as datum_offset must not turn into subscripts.
  s += fmt::format("set multiplot layout {},{} title {} noenhanced\n", rows, columns,
                   gp_string(page.title));
  s += "set grid\nset key top right\nset ylabel 'observed - predicted depth (mm)'\n";
  for (std::size_t p = 0; p < n; ++p) {
    s += fmt::format("set xlabel {} noenhanced\n", gp_string(page.panels[p].covariate));
    s += "set xzeroaxis lt -1\n";
    s += plot_command({fmt::format("$r{} using 1:($2*1000) with points pt 7 ps 0.6 lc rgb '{}' "
                                   "title {} noenhanced",
                                   p, kColors[1], gp_string(page.before_label)),
                       fmt::format("$r{} using 1:($3*1000) with points pt 5 ps 0.5 lc rgb '{}' "
                                   "title {} noenhanced",
                                   p, kColors[0], gp_string(page.after_label))});
  }
  if (page.map) s += map_commands(*page.map);
  s += "unset multiplot\n";
  return s;
}

void write_residual_plot(const PlotTarget& target, const ResidualPage& page, std::ostream& log) {
  write_gnuplot(
      target,
      [&](const std::string& output) { return residual_plot_script(page, target.format, output); },
      log);
}

}  // namespace soilpen::cli
