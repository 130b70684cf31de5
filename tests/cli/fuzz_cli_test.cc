// A fuzz test of the project's own (issue 16): a deterministic corpus of mutated campaign specs and
// model files — truncation, byte flips, huge numbers, nan/inf, deep nesting, long keys, duplicate
// keys, wrong types, stray bytes, deleted lines — each read by `shc campaign check` and a share of
// them by `shc campaign run --limit 1`. Every answer is exit 0 or 2, never a signal or another
// code, and an exit 2 leaves no database behind. Seeded: the same corpus on every run.

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/support/run_command.h"

namespace shc {
namespace {

const std::string kShc = SHC_CLI;
const std::string kModel = std::string(SHC_SOURCE_DIR) + "/campaigns/models/xcell60.toml";

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A valid spec of short flights, with a dispersion of each kind, a scene and traces.
std::string BaseSpec(const std::string& model) {
  return "[campaign]\nname = \"fuzz\"\nseed = 5\nflights = 6\ndesign = \"lhs\"\narms = [\"shc\", \"no_ftc\"]\n"
         "duration_s = 0.4\nmodel = \"" + model + "\"\n[controller]\nmode = \"lqr\"\n"
         "[scene]\npath = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0]]\ngoal_tolerance_m = 0.5\n"
         "[fault]\nfault_free_share = 0.2\n"
         "actuator = { dist = \"choice\", values = [\"left\", \"right\", \"back\", \"tail\"], weights = [1, 2, 1, 1] }\n"
         "kind = \"abrupt\"\ntime_s = { dist = \"uniform\", min = 0.1, max = 0.3 }\n"
         "lambda = { dist = \"truncated_normal\", mean = 0.5, sd = 0.2, min = 0.0, max = 1.0 }\n"
         "bias = { dist = \"truncated_normal\", mean = 0.0, sd = 0.01, min = -0.1, max = 0.1 }\n"
         "[initial]\nposition_offset_m = { dist = \"normal\", mean = 0.0, sd = 0.05 }\n"
         "[noise]\nscale = 1.0\n[traces]\npolicy = \"first\"\nfirst = 1\nevery = 5\n";
}

class Mutator {
 public:
  explicit Mutator(std::uint64_t seed) : rng_(seed) {}

  std::string Mutate(std::string text) {
    const int n = Pick(1, 3);
    for (int k = 0; k < n && !text.empty(); ++k) text = MutateOnce(text);
    return text;
  }

 private:
  int Pick(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng_); }
  std::size_t Position(const std::string& text) {
    return std::uniform_int_distribution<std::size_t>(0, text.size() - 1)(rng_);
  }
  std::vector<std::string> Lines(const std::string& text) {
    std::vector<std::string> lines;
    std::stringstream ss(text);
    for (std::string line; std::getline(ss, line);) lines.push_back(line);
    return lines;
  }
  static std::string Join(const std::vector<std::string>& lines) {
    std::string out;
    for (const std::string& l : lines) out += l + "\n";
    return out;
  }
  std::string Deep() {
    static const int kDepths[] = {63, 64, 65, 2000, 50000};
    const int depth = kDepths[Pick(0, 4)];
    switch (Pick(0, 2)) {
      case 0: {
        std::string key = "a";
        for (int i = 1; i < depth; ++i) key += ".a";
        return key + " = 1";
      }
      case 1: return "x = " + std::string(static_cast<std::size_t>(depth), '[') + std::string(static_cast<std::size_t>(depth), ']');
      default: {
        std::string v = "1";
        for (int i = 0; i < depth; ++i) v = "{ a = " + v + " }";
        return "y = " + v;
      }
    }
  }

  std::string MutateOnce(const std::string& text) {
    static const char* const kNumbers[] = {"1e308", "-1e308", "1e309", "nan", "inf", "-inf", "-0.0", "0",
                                           "1e-320", "99999999999999999999", "-9223372036854775808", "5e-324"};
    static const char* const kValues[] = {"\"s\"", "[1, 2]", "{ a = 1 }", "true", "1979-05-27", "[]", "\"\"", "-1"};
    std::vector<std::string> lines = Lines(text);
    const std::size_t line = lines.empty() ? 0 : std::uniform_int_distribution<std::size_t>(0, lines.size() - 1)(rng_);
    switch (Pick(0, 9)) {
      case 0:  // truncation
        return text.substr(0, Position(text));
      case 1: {  // byte flip
        std::string out = text;
        out[Position(out)] ^= static_cast<char>(1 << Pick(0, 7));
        return out;
      }
      case 2: {  // a number replaced by a huge, tiny or non-finite one
        std::string out = text;
        const std::size_t at = out.find_first_of("0123456789", Position(out));
        if (at == std::string::npos) return out;
        const std::size_t end = out.find_first_not_of("0123456789.e-+", at);
        return out.replace(at, end == std::string::npos ? std::string::npos : end - at, kNumbers[Pick(0, 11)]);
      }
      case 3:  // deep nesting
        lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(line), Deep());
        return Join(lines);
      case 4:  // a long key
        lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(line), std::string(100000, 'k') + " = 1");
        return Join(lines);
      case 5:  // a duplicate key (or table)
        if (!lines.empty()) lines.insert(lines.begin() + static_cast<std::ptrdiff_t>(line), lines[line]);
        return Join(lines);
      case 6: {  // a value of the wrong type
        if (lines.empty()) return text;
        const std::size_t eq = lines[line].find(" = ");
        if (eq != std::string::npos) lines[line] = lines[line].substr(0, eq + 3) + kValues[Pick(0, 7)];
        return Join(lines);
      }
      case 7: {  // stray bytes
        static const char kBytes[] = {'\0', '\xff', '"', '[', '\n', '\'', '=', '#', '\\'};
        std::string out = text;
        out.insert(out.begin() + static_cast<std::ptrdiff_t>(Position(out)), kBytes[Pick(0, 8)]);
        return out;
      }
      case 8:  // a deleted line
        if (!lines.empty()) lines.erase(lines.begin() + static_cast<std::ptrdiff_t>(line));
        return Join(lines);
      default: {  // a value replaced by a huge array
        if (lines.empty()) return text;
        const std::size_t eq = lines[line].find(" = ");
        std::string big = "[";
        for (int i = 0; i < 20000; ++i) big += "1.0, ";
        if (eq != std::string::npos) lines[line] = lines[line].substr(0, eq + 3) + big + "1.0]";
        return Join(lines);
      }
    }
  }

  std::mt19937_64 rng_;
};

// `shc ARGS`: exit 0 or 2 (never a signal, never 1 or 139), and no `db` after an exit 2.
int ExpectCleanAnswer(const std::string& args, const std::string& db, const std::string& what) {
  const test::CommandResult r = test::Run(kShc + " " + args);
  EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 2) << what << ": exit " << r.exit_code << "\n" << r.err.substr(0, 2000);
  if (r.exit_code == 2) {
    EXPECT_FALSE(r.err.empty()) << what << ": exit 2 without a message";
    if (!db.empty()) {
      EXPECT_FALSE(std::filesystem::exists(db)) << what << ": database left on exit 2";
    }
  }
  std::filesystem::remove(db);
  return r.exit_code;
}

constexpr int kMutants = 100;  // per corpus; every 4th is also run

// `write_mutant(i)` writes mutant i and returns the spec to read: check for each, run for every
// 4th. Both answers must occur (a corpus all refused for one reason would test little).
void ReadCorpus(const std::string& dir, const std::string& kind, const std::function<std::string(int)>& write_mutant) {
  test::WriteFile(dir + "/base.toml", BaseSpec(kModel));
  ASSERT_EQ(test::Run(kShc + " campaign check " + dir + "/base.toml").exit_code, 0) << "the base spec is valid";
  int accepted = 0;
  for (int i = 0; i < kMutants; ++i) {
    const std::string spec = write_mutant(i);
    const std::string what = kind + " mutant " + std::to_string(i) + " (" + spec + ")";
    if (ExpectCleanAnswer("campaign check " + spec, "", what) == 0) ++accepted;
    if (i % 4 == 0) ExpectCleanAnswer("campaign run " + spec + " --db " + dir + "/r.sqlite --limit 1", dir + "/r.sqlite", what);
  }
  EXPECT_GT(accepted, 0);
  EXPECT_LT(accepted, kMutants);
  std::printf("%s: %d of %d mutants accepted\n", kind.c_str(), accepted, kMutants);
}

TEST(FuzzCliTest, MutatedSpecsAreAcceptedOrRefusedNeverACrash) {
  const std::string dir = test::FreshDirectory("fuzz_spec");
  Mutator mutator(20261219);
  ReadCorpus(dir, "spec", [&](int i) {
    const std::string spec = dir + "/m" + std::to_string(i) + ".toml";
    test::WriteFile(spec, mutator.Mutate(BaseSpec(kModel)));
    return spec;
  });
}

TEST(FuzzCliTest, MutatedModelFilesAreAcceptedOrRefusedNeverACrash) {
  const std::string dir = test::FreshDirectory("fuzz_model");
  const std::string model = ReadFile(kModel);
  ASSERT_FALSE(model.empty());
  Mutator mutator(777);
  ReadCorpus(dir, "model", [&](int i) {
    const std::string path = dir + "/model" + std::to_string(i) + ".toml";
    test::WriteFile(path, mutator.Mutate(model));
    const std::string spec = dir + "/s" + std::to_string(i) + ".toml";
    test::WriteFile(spec, BaseSpec(path));
    return spec;
  });
}

}  // namespace
}  // namespace shc
