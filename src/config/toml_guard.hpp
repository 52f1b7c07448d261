#pragma once
// A pre-check every TOML text passes before toml++ parses it. toml++ 3.3.0 (Debian 12) reaches
// __builtin_unreachable() in is_non_ascii_horizontal_whitespace() for U+00A1..U+0499, U+2C5E..U+3057 and
// U+FB26..U+FEFE (bar U+3000) where it expects whitespace (outside strings and comments, or after a line-ending
// backslash in a multi-line string): undefined behaviour, found by the config fuzzer. TOML allows non-ASCII only inside
// strings and comments, so refusing those code points elsewhere loses nothing and names where they are.
#include <toml++/toml.h>

#include <string>
#include <string_view>

#include "base/error.hpp"

namespace rangesift::config {

Status check_toml_text(std::string_view text, const std::string& name);

// Every TOML text the product reads goes through here: the check above, then toml++, whose errors come back as
// "name:line:column: description".
Result<toml::table> parse_toml_text(std::string_view text, const std::string& name);
// A whole text file; "PATH: cannot read the WHAT" (with errno) when it cannot be opened.
Result<std::string> read_text_file(const std::string& path, std::string_view what);
// Both: a TOML file read and parsed, every error naming the path.
Result<toml::table> parse_toml_file(const std::string& path, std::string_view what);

}  // namespace rangesift::config
