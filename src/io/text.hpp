// Small text helpers shared by the CSV and TOML readers (private to the library).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace soilpen::io_detail {

/// `s` without leading and trailing white space.
std::string_view trim(std::string_view s);
/// The comma-separated cells of `line`, each trimmed.
std::vector<std::string_view> split_commas(std::string_view line);
/// Parses the whole of `text` as a finite double; nullopt otherwise.
std::optional<double> parse_finite(std::string_view text);
std::string join(const std::vector<std::string>& items, std::string_view separator);
/// ASCII lower case.
std::string lower(std::string_view s);
/// Levenshtein distance (for "did you mean" suggestions).
std::size_t edit_distance(std::string_view a, std::string_view b);
/// The whole file as bytes; InputError for a folder or an unreadable file.
std::string read_whole_file(const std::filesystem::path& path);

}  // namespace soilpen::io_detail
