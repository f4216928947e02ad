// The input/output layer's generic pieces: the CSV table reader the subsystems' readers build
// on, an atomic file writer, SHA-256 and the data folder. The readers of each input format
// live beside their subsystem (read_soil in soil/soil.hpp, read_imitator in body/imitator.hpp,
// ...); each validates what it returns: a value that comes back is finite, in range and in
// SI units, and bad input throws InputError (errors.hpp) naming file, line, key and what was
// expected.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "soilpen/errors.hpp"

namespace soilpen {

/// A CSV file with a header row: named numeric columns. Blank lines and lines whose first
/// non-blank character is '#' are comments. Every cell must parse as a finite number, except
/// in the text columns the reader was told of (their numeric cells are NaN).
struct CsvTable {
  std::string file;
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;            ///< rows[i][j] is row i, column j
  std::vector<int> line_numbers;                    ///< 1-based file line of each row
  std::vector<std::string> text_columns;            ///< the text columns present in the file
  std::vector<std::vector<std::string>> text_rows;  ///< text_rows[i][k]: row i, text column k

  /// Index of a column; throws InputError naming the file if it is absent.
  std::size_t column(const std::string& name) const;
  bool has_column(const std::string& name) const;
  std::vector<double> values(const std::string& name) const;
  /// The cells of a text column ("" for every row when the column is absent).
  std::vector<std::string> text(const std::string& name) const;
};

/// Reads a CSV; `required` columns must be present. Throws InputError on an unreadable file,
/// an empty file, a ragged row, or a non-numeric/non-finite cell (naming line and column).
/// Columns named in `text_columns` may hold any text (they are not parsed as numbers).
CsvTable read_csv(const std::filesystem::path& path, const std::vector<std::string>& required,
                  const std::vector<std::string>& text_columns = {});

/// Writes `contents` to `path`, the one writer of every output file. What it does depends on
/// what `path` is:
/// - a regular file, or nothing yet: whole or not at all, through the temporary
///   `<path>.tmp.<pid>` in the same folder renamed over it;
/// - a symbolic link (or a chain of them): as above for the file at its end, so the link is
///   kept (a dangling link gets its target created);
/// - anything else that exists (a character device such as /dev/null or a terminal, a FIFO,
///   a socket, a link to one, or a link into a process's descriptors such as /dev/stdout;
///   written_in_place): written in place as a stream; a device is never replaced by a file.
/// Before a temporary is made, those left beside the target by a writer that was killed
/// (`<target>.tmp.<pid>` whose process no longer exists) are removed. Throws InputError if the
/// folder is not writable or `path` is a folder.
void write_file_atomically(const std::filesystem::path& path, const std::string& contents);

/// The file a write to `path` lands in: `path`, or, for a symbolic link, the end of its chain
/// of links (a relative link resolved against the link's folder; the end need not exist).
/// Throws InputError on a loop of links (more than 40).
std::filesystem::path resolve_links(const std::filesystem::path& path);

/// True when write_file_atomically writes `path` in place as a stream rather than replacing
/// it: a device, a FIFO or a socket (or a link to one), or a link into a process's file
/// descriptors (/dev/stdout, /dev/fd/N, /proc/self/fd/N).
bool written_in_place(const std::filesystem::path& path);

/// True when `a` and `b` name the same existing file (std::filesystem::equivalent: through
/// symbolic and hard links and any spelling of the path); false when either does not exist.
bool same_file(const std::filesystem::path& a, const std::filesystem::path& b);

/// SHA-256 (FIPS 180-4) of `bytes`, as 64 lower-case hex digits.
std::string sha256_hex(std::string_view bytes);

/// SHA-256 of the bytes of the file at `path`, as 64 lower-case hex digits. Throws
/// InputError if the file cannot be read (or is a folder).
std::string sha256_file(const std::filesystem::path& path);

/// The bytes of the regular file at `path`, at most `max_bytes` of them; std::nullopt when
/// nothing is there. Anything else is refused with an InputError naming the file: a
/// symbolic link (whatever it points to), a FIFO, a device, a socket or a folder, and a
/// file over the bound. The file is opened with O_NOFOLLOW | O_NONBLOCK and checked with
/// fstat on the open descriptor, so that a FIFO cannot block the open and a device or a link
/// swapped in after a check is never read.
std::optional<std::string> read_regular_file(const std::filesystem::path& path,
                                             std::uintmax_t max_bytes);

/// The running program's identity: the path, size and modification time of /proc/self/exe
/// (a rebuilt or replaced binary has another size or time); empty when it cannot be told.
std::string program_identity();

/// The project's data folder (the source tree's data/ unless SOILPEN_DATA_DIR is set).
std::filesystem::path default_data_dir();

}  // namespace soilpen
