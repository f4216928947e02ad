// Shared by the libFuzzer targets (fuzz/*.cpp, built by tools/fuzz with clang): each input
// is written to a file in a private temporary folder and given to a reader, because the
// readers take paths (they name the file in their errors). The contract checked is the one
// of include/soilpen/io/io.hpp: a reader returns validated values or throws InputError; any
// other exception, a sanitizer report or a broken invariant is a crash.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "soilpen/errors.hpp"

namespace soilpen::fuzz {

/// The private folder of this process, with a valid hydrostat CSV `h.csv` beside the
/// inputs, so that a soil input naming it reaches the hydrostat reader and the checks after
/// it.
inline const std::filesystem::path& folder() {
  static const std::filesystem::path dir = [] {
    char pattern[] = "/tmp/soilpen_fuzz_XXXXXX";
    const char* made = ::mkdtemp(pattern);
    if (made == nullptr) std::abort();
    const std::filesystem::path p(made);
    std::ofstream(p / "h.csv") << "ln_volume_ratio,pressure_MPa\n0,0\n-0.1,1.0\n-0.2,3.0\n";
    return p;
  }();
  return dir;
}

/// Writes the input to `name` in the private folder and returns its path.
inline std::filesystem::path write_input(const std::uint8_t* data, std::size_t size,
                                         const char* name) {
  const std::filesystem::path path = folder() / name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) std::abort();
  return path;
}

/// A broken post-condition of a reader: report and abort (libFuzzer saves the input).
[[noreturn]] inline void broken(const char* what) {
  std::fprintf(stderr, "soilpen fuzz: broken invariant: %s\n", what);
  std::abort();
}

}  // namespace soilpen::fuzz
