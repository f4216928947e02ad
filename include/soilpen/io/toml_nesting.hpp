// A bound on the nesting depth of a TOML text, checked before the parser sees it: toml++
// descends recursively into nested tables, dotted keys, arrays and inline tables, so a file
// nested some ten thousand levels deep (a header [a.a.a...], a key a.a.a... = 1, a value
// [[[...]]] or { a = { a = ... }}) overflows the stack. No input of the project comes near
// the bound (the deepest, [input.NAME] keys, are 3 levels).
#pragma once

#include <string>
#include <string_view>

namespace soilpen {

/// Levels of nesting a TOML input may have: table header parts, dotted key parts, arrays
/// and inline tables, counted together.
inline constexpr int kMaxTomlNesting = 32;

/// Scans `text` (outside strings and comments) in one pass; throws InputError naming `file`,
/// the line and the bound where the nesting exceeds kMaxTomlNesting. Says nothing about
/// whether the text is otherwise valid TOML (the parser does).
void check_toml_nesting(std::string_view text, const std::string& file);

}  // namespace soilpen
