// A content-keyed on-disk cache of derived resistance laws (derive_soil_law), so that a
// whole `soilpen simulate` or `soilpen law` process does not repeat the ~50 ms derivation
// (hydrostat fit + cavity-expansion table + law fit) for a soil it has derived before.
//
// Key: SHA-256 of a text holding the format version, the identity of the running program
// (path, size and modification time of /proc/self/exe: a rebuilt program never reads an
// entry of another build), the SHA-256 of the soil file and of the hydrostat file, every
// parsed input the derivation reads (Mat 14 constants, hydrostat points, bit-exact as
// hex-floats) and the options. An entry is <key>.json in the folder, written with
// write_file_atomically; it repeats the key text and carries the SHA-256 of its content (key
// text and law as written). It is used only if it is a regular file (not a link, FIFO or
// device: read with read_regular_file, at most 4 MiB), parses, carries the same key text,
// matches its checksum (an entry edited by hand, even by one digit, does not) and gives
// finite, valid values. An entry that is there but fails any of these is derived again and
// replaced, with a note naming the file on stderr; a path that is not a regular file is
// never replaced.
// Doubles round-trip exactly through the JSON, so a cached law is bit-identical to a derived
// one. Laws from a [resistance] override are not cached (there is nothing to derive).
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "soilpen/soil/soil.hpp"
#include "soilpen/soil/soil_law.hpp"

namespace soilpen {

/// The cache folder: $XDG_CACHE_HOME/soilpen, else $HOME/.cache/soilpen; none when
/// SOILPEN_LAW_CACHE=off (or 0) or neither variable is set.
std::optional<std::filesystem::path> default_law_cache_dir();

/// The key text described above (empty when the program or an input file cannot be
/// identified: the law is then not cached).
std::string law_cache_key_text(const Soil& soil, const SoilLawOptions& options = {});

/// derive_soil_law through the cache in `dir` (no cache when dir is empty). A cache that
/// cannot be read or written never fails the call: the law is then derived. Errors of the
/// derivation itself propagate as from derive_soil_law (and are not cached).
SoilLaw derive_soil_law_cached(
    const Soil& soil, const SoilLawOptions& options = {},
    const std::optional<std::filesystem::path>& dir = default_law_cache_dir());

}  // namespace soilpen
