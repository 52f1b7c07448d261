#include "config/toml_guard.hpp"

#include <gtest/gtest.h>

#include "config/config.hpp"

namespace rangesift::config {
namespace {

// U+03D9 (Greek koppa) where toml++ 3.3.0 expects whitespace: its whitespace table reaches __builtin_unreachable().
constexpr std::string_view kFuzzerFind = "unown_key = \xcf\x99\xdf\xbd -r\ncutoff1y0\n";

TEST(TomlGuard, RefusesTheFuzzerInputWithWhereItIs) {
  auto st = check_toml_text(kFuzzerFind, "f.toml");
  ASSERT_FALSE(st);
  EXPECT_EQ(st.error().message(), "f.toml:1:13: character U+03D9 outside a string or comment");
  auto c = load_text(kFuzzerFind, "f.toml", ".", nullptr);
  ASSERT_FALSE(c);
  EXPECT_NE(c.error().message().find("U+03D9"), std::string::npos) << c.error().message();
}

TEST(TomlGuard, TheUpperBlockToo) {
  auto st = check_toml_text("\xef\xba\xbf", "f.toml");  // U+FEBF, the fuzzer's second find
  ASSERT_FALSE(st);
  EXPECT_EQ(st.error().message(), "f.toml:1:1: character U+FEBF outside a string or comment");
  EXPECT_FALSE(check_toml_text("k = 1 \xef\xad\xbf", "f.toml"));  // U+FB7F, the third
  EXPECT_FALSE(check_toml_text("k = 1 \xe2\xb1\x9e", "f.toml"));  // U+2C5E, the block in between
  EXPECT_TRUE(check_toml_text("k = 1\xe3\x80\x80\n", "f.toml"));  // U+3000 is whitespace toml++ knows
  EXPECT_TRUE(check_toml_text("\xef\xbb\xbfk = 1\n", "f.toml"));  // a UTF-8 byte-order mark (U+FEFF) is fine
}

TEST(TomlGuard, NonAsciiInStringsAndCommentsIsFine) {
  EXPECT_TRUE(check_toml_text("# Привет, ϙ\nname = \"Ελληνικά ϙ\"\nlit = 'ПРОБА'\n", "f.toml"));
  EXPECT_TRUE(check_toml_text("ml = \"\"\"\nà \\\" ϙ\n\"\"\"\nml2 = '''ϙ'''\nesc = \"\\\"ϙ\"\n", "f.toml"));
  EXPECT_TRUE(check_toml_text("k = 1\n\xc2\xa0", "f.toml"));  // U+00A0 itself is whitespace toml++ knows
}

// A quote inside a bare token (after "-5[") opens no string for toml++: its value scanner reads on past it, so a
// U+03CC further on reaches the same unreachable branch (the fuzzer's fourth find).
TEST(TomlGuard, AQuoteInsideABareTokenOpensNoString) {
  constexpr std::string_view kFind = "toff2 = -5[seoY__NSt6localez:x\"oe\x01``\xcf\x8c`_kx.\"";
  auto st = check_toml_text(kFind, "f.toml");
  ASSERT_FALSE(st);
  EXPECT_EQ(st.error().message(), "f.toml:1:37: character U+03CC outside a string or comment");
  EXPECT_FALSE(check_toml_text("k = 5\"\xcf\x8c\"\n", "f.toml"));
  // Quotes at a key or value start still open strings, also after a comment or on the next line of an array.
  EXPECT_TRUE(check_toml_text("a = 1 # x\n\"\xcf\x8c\" = 2\nb = [\n  \"\xcf\x8c\",  # y\n  '\xcf\x8c'\n]\n", "f.toml"));
  EXPECT_TRUE(check_toml_text("t = {k=\"\xcf\x8c\"}\nd.\"\xcf\x8c\" = 1\n[\"\xcf\x8c\"]\n", "f.toml"));
}

TEST(TomlGuard, ALineEndingBackslashSkipsWhitespaceUpToTheNextCharacter) {
  auto st = check_toml_text("a = 1\nml = \"\"\"x \\\n   \xd0\x96\"\"\"\n", "f.toml");
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message().find("f.toml:3:4: character U+0416"), std::string::npos) << st.error().message();
  EXPECT_TRUE(check_toml_text("ml = \"\"\"x \\\n   y\xd0\x96\"\"\"\n", "f.toml"));
}

}  // namespace
}  // namespace rangesift::config
