// The module graph of the README ("module graph" block) is the real one: every #include of
// "engine/<module>/…" or "analysis/<module>/…" in engine/ and analysis/, and every shc::<module>
// a CMakeLists.txt there links, stays inside what the including module may use — its line of the
// table and, through them, what those modules use — and every module on a line is really used.
// The table lives only in the README.

#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/docs/source_tree.h"

namespace shc::test {
namespace {

using Graph = std::map<std::string, std::set<std::string>>;  // module -> modules on its line
constexpr const char* kMarker = "<!-- module graph:";

// Parses the fenced block after the marker: "module  dep dep  (comment)"; "-" means none.
Graph ParseGraph(const std::string& readme, std::string* error) {
  Graph g;
  const std::size_t marker = readme.find(kMarker);
  if (marker == std::string::npos) {
    *error = std::string("README.md has no \"") + kMarker + "\" block";
    return g;
  }
  std::istringstream in(readme.substr(marker));
  std::string line;
  std::getline(in, line);  // the marker
  std::getline(in, line);  // the opening fence
  while (std::getline(in, line) && line.rfind("```", 0) != 0) {
    const std::string body = line.substr(0, line.find('('));
    std::istringstream words(body);
    std::string module, dep;
    if (!(words >> module)) continue;
    std::set<std::string>& deps = g[module];
    while (words >> dep) {
      if (dep != "-") deps.insert(dep);
    }
  }
  if (g.empty()) *error = "README.md's module graph block is empty";
  return g;
}

// The modules `module` may use: the transitive closure of its line (not itself).
std::set<std::string> Allowed(const Graph& g, const std::string& module) {
  std::set<std::string> out;
  std::vector<std::string> todo = {module};
  while (!todo.empty()) {
    const std::string m = todo.back();
    todo.pop_back();
    const auto it = g.find(m);
    if (it == g.end()) continue;
    for (const std::string& d : it->second) {
      if (out.insert(d).second) todo.push_back(d);
    }
  }
  out.erase(module);
  return out;
}

std::string Join(const std::set<std::string>& s) {
  std::string out;
  for (const std::string& x : s) out += (out.empty() ? "" : " ") + x;
  return out.empty() ? "nothing" : out;
}

// Violations in one file of `module`: includes of modules it may not use ("line: what").
std::vector<std::string> IncludeViolations(const Graph& g, const std::string& module, const std::string& text) {
  static const std::regex kInclude(R"(^\s*#\s*include\s+"(engine|analysis)/([a-z0-9_]+)/)");
  const std::set<std::string> allowed = Allowed(g, module);
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    std::smatch m;
    if (!std::regex_search(line, m, kInclude)) continue;
    const std::string used = m[2].str();
    if (used != module && allowed.count(used) == 0) {
      out.push_back(std::to_string(n) + ": " + module + " includes " + used + "; it may use " + Join(allowed));
    }
  }
  return out;
}

// Violations in one CMakeLists.txt of `module`: links to shc::<m> for a module m of the table that
// it may not use. Targets that are not modules (shc::csdp, shc::campaign_mpi, ...) are not checked.
std::vector<std::string> LinkViolations(const Graph& g, const std::string& module, const std::string& text) {
  static const std::regex kTarget(R"(shc::([a-z0-9_]+))");
  const std::set<std::string> allowed = Allowed(g, module);
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    const std::string code = line.substr(0, line.find('#'));
    for (auto it = std::sregex_iterator(code.begin(), code.end(), kTarget); it != std::sregex_iterator(); ++it) {
      const std::string used = (*it)[1].str();
      if (g.count(used) && used != module && allowed.count(used) == 0) {
        out.push_back(std::to_string(n) + ": " + module + " links shc::" + used + "; it may use " + Join(allowed));
      }
    }
  }
  return out;
}

// The modules a file names: "engine/<m>/" or "analysis/<m>/" includes and shc::<m> targets.
std::set<std::string> Uses(const std::string& text) {
  static const std::regex kUse(R"((?:#\s*include\s+"(?:engine|analysis)/|shc::)([a-z0-9_]+))");
  std::set<std::string> out;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), kUse); it != std::sregex_iterator(); ++it) {
    out.insert((*it)[1].str());
  }
  return out;
}

Graph ReadmeGraph() {
  std::string error;
  Graph g = ParseGraph(ReadSourceFile(SourceRoot() / "README.md"), &error);
  EXPECT_EQ(error, "");
  return g;
}

// The module directories: engine/<m> and analysis/<m> with a CMakeLists.txt.
std::map<std::string, std::string> ModuleDirs() {
  std::map<std::string, std::string> dirs;
  for (const char* top : {"engine", "analysis"}) {
    for (const auto& e : std::filesystem::directory_iterator(SourceRoot() / top)) {
      if (e.is_directory() && std::filesystem::exists(e.path() / "CMakeLists.txt")) {
        dirs[e.path().filename().string()] = std::string(top) + "/" + e.path().filename().string();
      }
    }
  }
  return dirs;
}

TEST(ModuleGraphTest, TheCheckFindsWhatItLooksFor) {
  std::string error;
  const Graph g = ParseGraph("x\n<!-- module graph: test -->\n```text\ncommon -\nmodel  common\n"
                             "fdd    model   (a comment naming planning)\nplanning model\n```\n",
                             &error);
  ASSERT_EQ(error, "");
  EXPECT_EQ(Join(Allowed(g, "fdd")), "common model");
  EXPECT_TRUE(IncludeViolations(g, "fdd", "#include \"engine/common/check.h\"\n#include \"engine/fdd/ekf.h\"\n").empty());
  EXPECT_EQ(IncludeViolations(g, "fdd", "// x\n#include \"engine/planning/isbp.h\"\n").size(), 1u);
  EXPECT_EQ(IncludeViolations(g, "model", "#include \"engine/fdd/ekf.h\"").size(), 1u);
  EXPECT_EQ(LinkViolations(g, "model", "  DEPS shc::common shc::fdd Eigen3::Eigen  # not shc::planning\n").size(), 1u);
  EXPECT_TRUE(LinkViolations(g, "fdd", "  DEPS shc::model shc::csdp\n").empty());
  EXPECT_EQ(Join(Uses("#include \"engine/model/x.h\"\n  DEPS shc::common Eigen3::Eigen\n")), "common model");
  ParseGraph("no block here", &error);
  EXPECT_NE(error, "");
}

TEST(ModuleGraphTest, EveryModuleHasALineAndEveryLineAModule) {
  const Graph g = ReadmeGraph();
  const std::map<std::string, std::string> dirs = ModuleDirs();
  for (const auto& [module, dir] : dirs) EXPECT_TRUE(g.count(module)) << dir << " is missing from the README's graph";
  for (const auto& [module, deps] : g) {
    EXPECT_TRUE(dirs.count(module)) << "the README's graph names " << module << ", which is no module directory";
    for (const std::string& d : deps) EXPECT_TRUE(g.count(d)) << module << " uses " << d << ", which has no line";
  }
}

TEST(ModuleGraphTest, IncludesAndLinksFollowTheGraph) {
  const Graph g = ReadmeGraph();
  int includes_checked = 0;
  for (const auto& [module, dir] : ModuleDirs()) {
    for (const std::string& f : SourceFiles(dir, {".h", ".cc", ".h.in"})) {
      const std::string text = ReadSourceFile(SourceRoot() / f);
      for (std::size_t p = text.find("#include \""); p != std::string::npos; p = text.find("#include \"", p + 1)) {
        ++includes_checked;
      }
      for (const std::string& v : IncludeViolations(g, module, text)) ADD_FAILURE() << f << ":" << v;
    }
    for (const std::string& f : SourceFiles(dir, {"CMakeLists.txt"})) {
      for (const std::string& v : LinkViolations(g, module, ReadSourceFile(SourceRoot() / f))) {
        ADD_FAILURE() << f << ":" << v;
      }
    }
  }
  EXPECT_GT(includes_checked, 200) << "too few includes found: is " << SHC_SOURCE_DIR << " the source tree?";
}

// The README's graph is the real one, not a looser one: every module on a line is used.
TEST(ModuleGraphTest, EveryDeclaredDependencyIsUsed) {
  const Graph g = ReadmeGraph();
  for (const auto& [module, dir] : ModuleDirs()) {
    std::set<std::string> used;
    for (const std::string& f : SourceFiles(dir, {".h", ".cc", ".h.in", "CMakeLists.txt"})) {
      for (const std::string& m : Uses(ReadSourceFile(SourceRoot() / f))) used.insert(m);
    }
    const auto line = g.find(module);
    if (line == g.end()) continue;  // reported by EveryModuleHasALineAndEveryLineAModule
    for (const std::string& d : line->second) {
      EXPECT_TRUE(used.count(d)) << "README.md: " << module << " is declared to use " << d << ", but nothing in "
                                 << dir << " includes or links it";
    }
  }
}

}  // namespace
}  // namespace shc::test
