// docs/ is self-contained: no file of the repository cites a note that lives outside it, and every
// citation of a docs page ("docs/model.md §5.2", "docs/lmi.md §\"Determinism\"", "docs/REPORT.md
// §Bins") names a page that exists and, if it gives a section, a heading of that page.

#include <cctype>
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

// The scanned part of the tree, and the kinds of files that carry comments or prose.
const std::vector<std::string> kScannedDirs = {"engine", "analysis", "schemas", "campaigns", "docs", "tests",
                                               "cmake",  "scripts",  "bench"};
const std::vector<std::string> kScannedTopFiles = {"README.md", "CONTRIBUTING.md", "CMakeLists.txt"};
const std::vector<std::string> kTextSuffixes = {".h",   ".cc",  ".in",  ".md", ".toml", ".sql",
                                                ".json", ".txt", ".cmake", ".sh", ".sbatch"};
// Files larger than this are data (weights), not prose.
constexpr std::size_t kMaxScannedBytes = 4u << 20;

// Notes outside the repository that a reader does not have. Spelt in two pieces so that this
// file does not cite them itself.
std::vector<std::string> OutsideNotes() {
  return {std::string("DESIGN") + " §",        std::string("DESIGN") + ".md",
          std::string("heli-") + "model.md",   std::string("sdp-") + "lmi.md",
          std::string("campaign-") + "metrics.md", std::string("shared/") + "reference"};
}

struct Finding {
  int line = 0;
  std::string what;
};

int LineOf(const std::string& text, std::size_t pos) {
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(pos), '\n'));
}

std::vector<Finding> OutsideCitations(const std::string& text) {
  std::vector<Finding> out;
  for (const std::string& note : OutsideNotes()) {
    for (std::size_t pos = text.find(note); pos != std::string::npos; pos = text.find(note, pos + 1)) {
      out.push_back({LineOf(text, pos), "cites \"" + note + "\", which is outside the repository"});
    }
  }
  return out;
}

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// The headings of a Markdown page: their leading section numbers ("5.2" of "### 5.2 Trim", "5" of
// "## 5. Published numbers") and their lower-case text.
struct Headings {
  std::set<std::string> numbers;
  std::vector<std::string> texts;
};

Headings ReadHeadings(const std::string& page) {
  static const std::regex kHeading(R"(^#+\s+(.*)$)");
  static const std::regex kNumber(R"(^([0-9]+(\.[0-9]+)*)\.?(\s|$))");
  Headings h;
  std::istringstream in(page);
  std::string line;
  bool fenced = false;
  while (std::getline(in, line)) {
    if (line.rfind("```", 0) == 0) fenced = !fenced;
    std::smatch m;
    if (fenced || !std::regex_match(line, m, kHeading)) continue;
    const std::string text = m[1].str();
    h.texts.push_back(Lower(text));
    std::smatch n;
    if (std::regex_search(text, n, kNumber)) h.numbers.insert(n[1].str());
  }
  return h;
}

// Citations of docs pages in `text` that do not resolve; `pages` maps a page name ("model") to
// its headings, for the pages that exist.
std::vector<Finding> BrokenDocsCitations(const std::string& text, const std::map<std::string, Headings>& pages,
                                         int* citations) {
  static const std::regex kCitation(
      "docs/([A-Za-z0-9_-]+)\\.md(?: §(?:\"([^\"]+)\"|([0-9]+(?:\\.[0-9]+)*)|([A-Za-z][A-Za-z-]*)))?");
  std::vector<Finding> out;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), kCitation); it != std::sregex_iterator(); ++it) {
    const std::smatch& m = *it;
    ++*citations;
    const int line = LineOf(text, static_cast<std::size_t>(m.position(0)));
    const auto page = pages.find(m[1].str());
    if (page == pages.end()) {
      out.push_back({line, "cites docs/" + m[1].str() + ".md, which does not exist"});
      continue;
    }
    if (m[3].matched && page->second.numbers.count(m[3].str()) == 0) {
      out.push_back({line, "cites " + m.str(0) + ", but the page has no heading numbered " + m[3].str()});
    }
    const std::string word = m[2].matched ? m[2].str() : m[4].str();
    if (!word.empty()) {
      const std::string w = Lower(word);
      bool found = false;
      for (const std::string& t : page->second.texts) found = found || t.find(w) != std::string::npos;
      if (!found) out.push_back({line, "cites " + m.str(0) + ", but no heading of the page contains \"" + word + "\""});
    }
  }
  return out;
}

std::map<std::string, Headings> DocsPages() {
  std::map<std::string, Headings> pages;
  for (const std::string& path : SourceFiles("docs", {".md"})) {
    const std::string name = path.substr(5, path.size() - 5 - 3);  // docs/<name>.md
    if (name.find('/') == std::string::npos) pages[name] = ReadHeadings(ReadSourceFile(SourceRoot() / path));
  }
  return pages;
}

std::vector<std::string> ScannedFiles() {
  std::vector<std::string> files;
  for (const std::string& dir : kScannedDirs) {
    for (const std::string& f : SourceFiles(dir, kTextSuffixes)) files.push_back(f);
  }
  for (const std::string& f : kScannedTopFiles) {
    if (std::filesystem::is_regular_file(SourceRoot() / f)) files.push_back(f);
  }
  return files;
}

TEST(DocsLinksTest, TheCheckFindsWhatItLooksFor) {
  std::map<std::string, Headings> pages;
  pages["model"] = ReadHeadings("# Model\n## 5. Trim\n### 5.2 How\n### Reduction\n```\n## 9. fenced\n```\n");
  // Citations spelt in pieces, so that the scan of this file does not check them.
  auto cite = [](const std::string& rest) { return std::string("docs/") + rest; };
  int citations = 0;
  EXPECT_TRUE(BrokenDocsCitations("see " + cite("model.md §5.2") + " and §5, " + cite("model.md §Reduction"), pages,
                                  &citations)
                  .empty());
  EXPECT_EQ(BrokenDocsCitations(cite("model.md §5.3"), pages, &citations).size(), 1u);
  EXPECT_EQ(BrokenDocsCitations(cite("model.md §9"), pages, &citations).size(), 1u);
  EXPECT_EQ(BrokenDocsCitations(cite("model.md §\"Determinism\""), pages, &citations).size(), 1u);
  EXPECT_EQ(BrokenDocsCitations("// " + cite("frames.md: the frames"), pages, &citations).size(), 1u);
  EXPECT_EQ(citations, 6);
  EXPECT_EQ(OutsideCitations("x\n// see " + OutsideNotes()[2] + " §3\n").size(), 1u);
  EXPECT_EQ(OutsideCitations("x\n// see " + OutsideNotes()[2] + " §3\n")[0].line, 2);
  EXPECT_TRUE(OutsideCitations("the design (docs/design.md §3)").empty());
}

TEST(DocsLinksTest, NoFileCitesANoteOutsideTheRepository) {
  const std::vector<std::string> files = ScannedFiles();
  ASSERT_GT(files.size(), 200u) << "the source tree at " << SHC_SOURCE_DIR << " looks empty";
  for (const std::string& f : files) {
    const std::string text = ReadSourceFile(SourceRoot() / f);
    if (text.size() > kMaxScannedBytes) continue;
    for (const Finding& x : OutsideCitations(text)) ADD_FAILURE() << f << ":" << x.line << ": " << x.what;
  }
}

TEST(DocsLinksTest, EveryCitedDocsPageAndSectionExists) {
  const std::map<std::string, Headings> pages = DocsPages();
  ASSERT_TRUE(pages.count("model") && pages.count("frames") && pages.count("design") && pages.count("metrics"));
  int citations = 0;
  for (const std::string& f : ScannedFiles()) {
    const std::string text = ReadSourceFile(SourceRoot() / f);
    if (text.size() > kMaxScannedBytes) continue;
    for (const Finding& x : BrokenDocsCitations(text, pages, &citations)) {
      ADD_FAILURE() << f << ":" << x.line << ": " << x.what;
    }
  }
  // The code cites the docs in about 140 places; far fewer means the scan missed them.
  EXPECT_GT(citations, 80);
}

}  // namespace
}  // namespace shc::test
