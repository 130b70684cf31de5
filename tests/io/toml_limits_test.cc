// The limits checked before toml++ sees a document (toml_reader.h): dotted key segments, open
// arrays / inline tables and size — counted outside comments and strings only.

#include "engine/io/toml_reader.h"

#include <string>

#include <gtest/gtest.h>

namespace shc::io {
namespace {

std::string Key(int segments) {
  std::string key = "a";
  for (int i = 1; i < segments; ++i) key += ".a";
  return key;
}

TEST(TomlLimits, DottedSegmentsUpToTheLimitPass) {
  EXPECT_FALSE(CheckTomlLimits(Key(kMaxTomlDepth) + " = 1\n", "f"));
  EXPECT_TRUE(ParseTomlText(Key(kMaxTomlDepth) + " = 1\n", "f").ok());
  const std::optional<Diagnostic> d = CheckTomlLimits("x = 1\n" + Key(kMaxTomlDepth + 1) + " = 1\n", "f.toml");
  ASSERT_TRUE(d);
  EXPECT_EQ(d->file, "f.toml");
  EXPECT_EQ(d->line, 2);
  EXPECT_NE(d->rule.find("dotted segments"), std::string::npos) << d->rule;
  // The count restarts with every key, header and line.
  EXPECT_FALSE(CheckTomlLimits("[" + Key(40) + "]\n" + Key(40) + " = { " + Key(40) + " = 1, " + Key(40) + " = 2 }\n", "f"));
}

TEST(TomlLimits, DotsInStringsCommentsAndNumbersDoNotCount) {
  const std::string dots(500, '.');
  EXPECT_FALSE(CheckTomlLimits("a = \"" + dots + "\"\n", "f"));
  EXPECT_FALSE(CheckTomlLimits("a = '" + dots + "'\n", "f"));
  EXPECT_FALSE(CheckTomlLimits("a = \"\"\"\n" + dots + "\n\"\"\"\n", "f"));
  EXPECT_FALSE(CheckTomlLimits("a = '''" + dots + "\n" + dots + "'''\n", "f"));
  EXPECT_FALSE(CheckTomlLimits("a = \"\\\"" + dots + "\"\n", "f"));  // an escaped quote stays inside
  EXPECT_FALSE(CheckTomlLimits("# " + dots + "\na = 1\n", "f"));
  std::string numbers = "a = [";
  for (int i = 0; i < 200; ++i) numbers += "1.5, ";
  EXPECT_FALSE(CheckTomlLimits(numbers + "2.25]\n", "f"));
  // A quoted key segment is one segment, whatever it holds.
  EXPECT_FALSE(CheckTomlLimits("\"" + dots + "\".b = 1\n", "f"));
}

TEST(TomlLimits, NestingAndSizeAreLimited) {
  EXPECT_FALSE(CheckTomlLimits("a = " + std::string(kMaxTomlDepth, '[') + std::string(kMaxTomlDepth, ']') + "\n", "f"));
  const std::optional<Diagnostic> deep = CheckTomlLimits("a = " + std::string(100000, '['), "f");
  ASSERT_TRUE(deep);
  EXPECT_EQ(deep->column, 5 + kMaxTomlDepth);
  EXPECT_TRUE(CheckTomlLimits("a = " + std::string(kMaxTomlDepth + 1, '{'), "f"));
  EXPECT_TRUE(CheckTomlLimits(std::string(kMaxTomlBytes + 1, '#'), "f"));
  EXPECT_FALSE(CheckTomlLimits("# " + std::string(kMaxTomlBytes - 2, ' '), "f"));
  // What toml++ 3.3.0 overflowed its stack on is a diagnostic.
  const Result<toml::table> crash = ParseTomlText(Key(50000) + " = 1\n", "f");
  ASSERT_FALSE(crash.ok());
  EXPECT_NE(crash.errors()[0].rule.find("dotted segments"), std::string::npos);
}

TEST(TomlLimits, SyntaxErrorsKeepTheirPosition) {
  const Result<toml::table> r = ParseTomlText("a = 1\nb = = 2\n", "g.toml");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.errors()[0].file, "g.toml");
  EXPECT_EQ(r.errors()[0].line, 2);
  EXPECT_NE(r.errors()[0].rule.find("TOML syntax error"), std::string::npos);
}

}  // namespace
}  // namespace shc::io
