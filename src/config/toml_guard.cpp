#include "config/toml_guard.hpp"

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace rangesift::config {
namespace {

enum class Where : std::uint8_t { bare, comment, basic, literal, ml_basic, ml_literal };

// The code point starting at text[i] (0xFFFD for a broken sequence; toml++ reports those itself) and its length.
char32_t code_point(std::string_view text, std::size_t i, std::size_t& len) noexcept {
  const auto b0 = static_cast<unsigned char>(text[i]);
  const int n = b0 >= 0xF0 ? 4 : b0 >= 0xE0 ? 3 : b0 >= 0xC0 ? 2 : 1;
  len = 1;
  if (n == 1 || i + static_cast<std::size_t>(n) > text.size()) return 0xFFFD;
  char32_t c = b0 & (0x7F >> n);
  for (int k = 1; k < n; ++k) {
    const auto b = static_cast<unsigned char>(text[i + static_cast<std::size_t>(k)]);
    if ((b & 0xC0) != 0x80) return 0xFFFD;
    c = (c << 6) | (b & 0x3F);
  }
  len = static_cast<std::size_t>(n);
  return c;
}

// Exactly the inputs on which toml++ 3.3.0's is_non_ascii_horizontal_whitespace() falls through its switch: the
// same block arithmetic as its generated table (blocks of 0x3FA code points from U+00A0; blocks 0, 11 and 63 have
// a clear bit but no case).
constexpr bool unreachable_in_toml(char32_t c) noexcept {
  if (c < 0xA0 || c > 0xFEFF || c == 0xA0 || c == 0x3000 || c == 0xFEFF) return false;
  const auto block = (static_cast<std::uint64_t>(c) - 0xA0) / 0x3FA;
  return ((1ull << block) & 0x7FFFFFFFFFFFF75Eull) == 0 && block != 5 && block != 7;
}
static_assert(unreachable_in_toml(0x3D9) && unreachable_in_toml(0x2C5E) && unreachable_in_toml(0xFB7F));
static_assert(!unreachable_in_toml(0x3000) && !unreachable_in_toml(0x2000) && !unreachable_in_toml(0xFEFF));

bool starts(std::string_view text, std::size_t i, std::string_view what) noexcept {
  return text.substr(i, what.size()) == what;
}

// Where a quote opens a string for toml++: at a key or value start, i.e. after a line start, '=', '[', ',', '{' or a
// dotted key's '.' (spaces aside). Elsewhere it sits inside a bare token (invalid TOML), and toml++'s value scanner
// reads on past it, through what would look like a string's contents (the fuzzer's fourth find).
constexpr bool opens_string_after(char prev) noexcept {
  return prev == '\n' || prev == '=' || prev == '[' || prev == ',' || prev == '{' || prev == '.';
}

}  // namespace

Status check_toml_text(std::string_view text, const std::string& name) {
  Where where = Where::bare;
  char prev = '\n';       // the last character outside strings and comments, spaces aside
  bool trimming = false;  // after a line-ending backslash in a multi-line basic string: toml++ skips whitespace
  int line = 1, column = 1;
  for (std::size_t i = 0; i < text.size();) {
    const char ch = text[i];
    std::size_t len = 1;
    if (static_cast<unsigned char>(ch) >= 0x80) {
      const char32_t c = code_point(text, i, len);
      if ((where == Where::bare || trimming) && unreachable_in_toml(c)) {
        char cp[16];
        std::snprintf(cp, sizeof cp, "U+%04X", static_cast<unsigned>(c));
        return fail(Errc::bad_input, name + ":" + std::to_string(line) + ":" + std::to_string(column) + ": character " +
                                         cp + " outside a string or comment");
      }
      trimming = false;
    } else {
      const bool space = ch == ' ' || ch == '\t' || ch == '\r' || ch == '\n';
      if (trimming && !space) trimming = false;
      switch (where) {
        case Where::bare: {
          const bool opens = opens_string_after(prev);
          if (ch == '#') {
            where = Where::comment;
          } else if (opens && starts(text, i, R"(""")")) {
            where = Where::ml_basic, len = 3;
          } else if (opens && starts(text, i, "'''")) {
            where = Where::ml_literal, len = 3;
          } else if (opens && ch == '"') {
            where = Where::basic;
          } else if (opens && ch == '\'') {
            where = Where::literal;
          }
          if (ch == '\n' || !space) prev = ch;
          break;
        }
        case Where::comment:
          if (ch == '\n') where = Where::bare, prev = '\n';
          break;
        case Where::basic:
          if (ch == '\\' && i + 1 < text.size() && text[i + 1] != '\n') {
            len = 2;
          } else if (ch == '"' || ch == '\n') {
            where = Where::bare;
          }
          break;
        case Where::literal:
          if (ch == '\'' || ch == '\n') where = Where::bare;
          break;
        case Where::ml_basic:
          if (ch == '\\') {
            std::size_t j = i + 1;
            while (j < text.size() && (text[j] == ' ' || text[j] == '\t' || text[j] == '\r')) ++j;
            if (j < text.size() && text[j] == '\n') {
              trimming = true;
            } else if (i + 1 < text.size() && text[i + 1] != '\n') {
              len = 2;  // an escape: the next character is not a string end
            }
          } else if (starts(text, i, R"(""")")) {
            where = Where::bare, len = 3;
          }
          break;
        case Where::ml_literal:
          if (starts(text, i, "'''")) where = Where::bare, len = 3;
          break;
      }
    }
    for (std::size_t k = 0; k < len && i + k < text.size(); ++k) {
      if (text[i + k] == '\n') {
        ++line;
        column = 1;
      } else if ((static_cast<unsigned char>(text[i + k]) & 0xC0) != 0x80) {
        ++column;
      }
    }
    i += len;
  }
  return {};
}

Result<toml::table> parse_toml_text(std::string_view text, const std::string& name) {
  if (auto guard = check_toml_text(text, name); !guard) return std::unexpected(guard.error());
  try {
    return toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    std::ostringstream s;
    s << name << ':' << e.source().begin.line << ':' << e.source().begin.column << ": " << e.description();
    return fail(Errc::bad_input, s.str());
  }
}

Result<std::string> read_text_file(const std::string& path, std::string_view what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(Errc::not_found, path + ": cannot read the " + std::string(what), errno);
  std::ostringstream text;
  text << in.rdbuf();
  return std::move(text).str();
}

Result<toml::table> parse_toml_file(const std::string& path, std::string_view what) {
  auto text = read_text_file(path, what);
  if (!text) return std::unexpected(text.error());
  return parse_toml_text(*text, path);
}

}  // namespace rangesift::config
