// TOML access with validation (toml_reader.hpp).
#include "io/toml_reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "io/text.hpp"
#include "soilpen/io/toml_nesting.hpp"

namespace soilpen {

namespace {

// The scanner of check_toml_nesting: walks the text once, outside strings and comments,
// keeping the nesting level of what it reads.
//   - a table header [a.b.c] (or [[a.b.c]]) puts the keys after it at level 3;
//   - a key a.b = v at level L puts v at level L + 2 (each dotted part is a table);
//   - a value [ or { at level L opens an array or inline table whose elements or keys are at
//     level L + 1 (keys a.b inside { } again add their parts).
class NestingScan {
 public:
  NestingScan(std::string_view text, const std::string& file) : text_(text), file_(file) {}

  void run() {
    while (i_ < text_.size()) {
      const char c = text_[i_];
      if (c == '\n') {
        ++line_;
        ++i_;
        if (frames_.empty()) {  // a new statement
          key_mode_ = at_statement_start_ = true;
          level_ = table_level_;
        }
        continue;
      }
      if (c == ' ' || c == '\t' || c == '\r') {
        ++i_;
        continue;
      }
      if (c == '#') {
        while (i_ < text_.size() && text_[i_] != '\n') ++i_;
        continue;
      }
      if (key_mode_ && frames_.empty() && c == '[' && at_statement_start_) {
        header();
        continue;
      }
      at_statement_start_ = false;
      if (c == '"' || c == '\'') {
        skip_string();
        continue;
      }
      if (key_mode_) {
        key_char(c);
      } else {
        value_char(c);
      }
      ++i_;
    }
  }

 private:
  struct Frame {
    char kind;  // '[' array, '{' inline table
    int level;  // of the elements (array) or of the table itself (inline table)
  };

  void check(int level) const {
    if (level > kMaxTomlNesting)
      throw InputError(file_, line_, "",
                       fmt::format("TOML nested at most {} levels deep (tables, dotted keys, "
                                   "arrays and inline tables together)",
                                   kMaxTomlNesting));
  }

  // [a.b.c] or [[a.b.c]]: the level of the keys that follow.
  void header() {
    ++i_;
    if (i_ < text_.size() && text_[i_] == '[') ++i_;
    int parts = 1;
    while (i_ < text_.size() && text_[i_] != ']' && text_[i_] != '\n') {
      const char c = text_[i_];
      if (c == '"' || c == '\'') {
        skip_string();
        continue;
      }
      if (c == '.') check(++parts);
      ++i_;
    }
    while (i_ < text_.size() && text_[i_] == ']') ++i_;
    table_level_ = level_ = parts;
    at_statement_start_ = false;
  }

  void key_char(char c) {
    if (c == '.') {
      check(++level_);
    } else if (c == '=') {
      key_mode_ = false;
      check(++level_);  // the value's level
    } else if (c == '}' && !frames_.empty()) {
      close();  // an empty inline table { }
    }
  }

  void value_char(char c) {
    if (c == '[' || c == '{') {
      check(level_ + 1);
      frames_.push_back({c, c == '[' ? level_ + 1 : level_});
      if (c == '[') {
        level_ = frames_.back().level;
      } else {
        key_mode_ = true;
      }
    } else if (c == ']' || c == '}') {
      if (!frames_.empty()) close();
    } else if (c == ',' && !frames_.empty()) {
      if (frames_.back().kind == '{') {
        key_mode_ = true;
        level_ = frames_.back().level;
      } else {
        level_ = frames_.back().level;
      }
    }
  }

  // Closes the innermost array or inline table: back to the level of the value it was.
  void close() {
    const Frame f = frames_.back();
    frames_.pop_back();
    key_mode_ = false;
    level_ = f.kind == '[' ? f.level - 1 : f.level;
  }

  // Skips a basic or literal string, single- or multi-line, counting its lines.
  void skip_string() {
    const char q = text_[i_];
    const bool multi = text_.compare(i_, 3, std::string(3, q)) == 0;
    i_ += multi ? 3 : 1;
    while (i_ < text_.size()) {
      const char c = text_[i_];
      if (c == '\\' && q == '"') {
        i_ += 2;
        continue;
      }
      if (c == '\n') {
        ++line_;
        if (!multi) return;  // an unterminated string: the parser reports it
      }
      if (c == q && (!multi || text_.compare(i_, 3, std::string(3, q)) == 0)) {
        i_ += multi ? 3 : 1;
        while (multi && i_ < text_.size() && text_[i_] == q) ++i_;  // up to 2 quotes inside
        return;
      }
      ++i_;
    }
  }

  std::string_view text_;
  const std::string& file_;
  std::size_t i_ = 0;
  int line_ = 1;
  int table_level_ = 0, level_ = 0;
  bool key_mode_ = true, at_statement_start_ = true;
  std::vector<Frame> frames_;
};

}  // namespace

void check_toml_nesting(std::string_view text, const std::string& file) {
  NestingScan(text, file).run();
}

}  // namespace soilpen

namespace soilpen::io_detail {

namespace fs = std::filesystem;

int line_of(const toml::node& node) {
  return static_cast<int>(node.source().begin.line);
}

std::string dotted(std::string_view prefix, std::string_view key) {
  if (prefix.empty()) return std::string(key);
  return fmt::format("{}.{}", prefix, key);
}

const char* type_name(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a floating-point number";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::date:
      return "a date";
    case toml::node_type::time:
      return "a time";
    case toml::node_type::date_time:
      return "a date-time";
    case toml::node_type::none:
      break;
  }
  return "nothing";
}

toml::table parse_toml(const fs::path& path) {
  const std::string text = read_whole_file(path);
  check_toml_nesting(text, path.string());
  try {
    return toml::parse(text, path.string());
  } catch (const toml::parse_error& e) {
    throw InputError(path.string(), static_cast<int>(e.source().begin.line), "",
                     fmt::format("valid TOML ({})", e.description()));
  }
}

}  // namespace soilpen::io_detail
