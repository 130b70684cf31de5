#include "analysis/report/plots.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

extern char** environ;

namespace shc::report {
namespace {

namespace fs = std::filesystem;

// Single-quoted gnuplot string: no escapes are processed, a quote is doubled.
std::string Quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    out += c;
    if (c == '\'') out += '\'';
  }
  return out + "'";
}

std::string Number(double v) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  return buffer;
}

// A temporary directory removed on destruction.
class TempDir {
 public:
  TempDir() {
    std::string pattern = (fs::temp_directory_path() / "shc-report-XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) {
      throw std::runtime_error("cannot create a temporary directory for the plots: " +
                               std::string(std::strerror(errno)));
    }
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

void WriteText(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

std::string ReadText(const fs::path& path) {
  std::ifstream in(path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string Tics(const std::vector<std::string>& labels) {
  std::string s = "(";
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (i > 0) s += ", ";
    s += Quote(labels[i]) + " " + std::to_string(i);
  }
  return s + ")";
}

// Writes the data files of one plot and returns its gnuplot commands.
std::string PlotCommands(const PlotSpec& p, const fs::path& dir) {
  std::ostringstream g;
  const fs::path svg = dir / (p.id + ".svg");
  g << "reset\n";
  g << "set output " << Quote(svg.string()) << "\n";
  g << "set title " << Quote(p.title) << "\n";
  g << "set xlabel " << Quote(p.x_label) << "\nset ylabel " << Quote(p.y_label) << "\n";
  g << "set grid\nset key outside right top\n";
  if (p.log_x) g << "set logscale x\n";
  if (p.unit_x) g << "set xrange [0:1]\n";
  if (p.unit_y) g << "set yrange [0:1]\n";
  std::vector<std::string> clauses;
  if (p.kind == PlotSpec::Kind::kHeatmap) {
    const std::size_t ny = p.cells.size();
    const std::size_t nx = ny == 0 ? 0 : p.cells[0].size();
    std::ostringstream measured, empty;
    for (std::size_t y = 0; y < ny; ++y) {
      for (std::size_t x = 0; x < nx; ++x) {
        if (p.cells[y][x]) {
          measured << x << " " << y << " " << Number(*p.cells[y][x]) << " \"" << p.cell_text[y][x] << "\"\n";
        } else {
          empty << x << " " << y << " \"n=0\"\n";
        }
      }
    }
    const fs::path cells = dir / (p.id + "_cells.dat");
    const fs::path blanks = dir / (p.id + "_empty.dat");
    WriteText(cells, measured.str());
    WriteText(blanks, empty.str());
    g << "set palette defined (0 '#d73027', 0.5 '#fee08b', 1 '#1a9850')\nset cbrange [0:1]\n";
    g << "set cblabel 'P(safe)'\nunset grid\nunset key\n";
    g << "set xrange [-0.5:" << nx << "-0.5]\nset yrange [-0.5:" << ny << "-0.5]\n";
    g << "set xtics " << Tics(p.x_categories) << "\nset ytics " << Tics(p.y_categories) << "\n";
    if (!measured.str().empty()) {
      clauses.push_back(Quote(cells.string()) + " using 1:2:(0.5):(0.5):3 with boxxyerror fs solid 1.0 noborder fc palette notitle");
      clauses.push_back(Quote(cells.string()) + " using 1:2:(stringcolumn(4)) with labels notitle");
    }
    if (!empty.str().empty()) {
      clauses.push_back(Quote(blanks.string()) + " using 1:2:(0.5):(0.5) with boxxyerror fs pattern 2 lc rgb '#999999' notitle");
      clauses.push_back(Quote(blanks.string()) + " using 1:2:(stringcolumn(3)) with labels notitle");
    }
  } else {
    if (p.kind == PlotSpec::Kind::kErrorBars) {
      g << "set xtics " << Tics(p.x_categories) << "\n";
      g << "set xrange [-0.5:" << p.x_categories.size() << "-0.5]\n";
    }
    const double m = static_cast<double>(p.series.size());
    for (std::size_t i = 0; i < p.series.size(); ++i) {
      const PlotSeries& s = p.series[i];
      std::ostringstream data;
      const bool band = s.lower.size() == s.x.size() && s.upper.size() == s.x.size();
      for (std::size_t k = 0; k < s.x.size(); ++k) {
        data << Number(s.x[k]) << " " << Number(s.y[k]);
        if (band) data << " " << Number(s.lower[k]) << " " << Number(s.upper[k]);
        data << "\n";
      }
      const fs::path file = dir / (p.id + "_s" + std::to_string(i) + ".dat");
      WriteText(file, data.str());
      const std::string color = " lc " + std::to_string(i + 1);
      if (p.kind == PlotSpec::Kind::kErrorBars) {
        const double offset = (static_cast<double>(i) - (m - 1.0) / 2.0) * 0.08;
        clauses.push_back(Quote(file.string()) + " using ($1+" + Number(offset) + "):2:3:4 with yerrorbars pt 7" +
                          color + " title " + Quote(s.title));
      } else {
        if (band) {
          clauses.push_back(Quote(file.string()) + " using 1:3:4 with filledcurves fs transparent solid 0.15 noborder" +
                            color + " notitle");
        }
        clauses.push_back(Quote(file.string()) + " using 1:2 with " + (s.x.size() == 1 ? "points pt 7" : "lines lw 2") +
                          color + " title " + Quote(s.title));
      }
    }
  }
  if (clauses.empty()) {
    // Nothing to draw: an empty frame with a note, so the plot still exists.
    g << "unset key\nset label 1 'no data' at graph 0.5, graph 0.5 center\nplot [0:1][0:1] NaN notitle\n";
  } else {
    g << "plot ";
    for (std::size_t i = 0; i < clauses.size(); ++i) g << (i > 0 ? ", \\\n     " : "") << clauses[i];
    g << "\n";
  }
  g << "unset output\n";
  return g.str();
}

// Drops the XML prolog and prefixes every id and #reference with "<prefix>-".
std::string InlineSvg(const std::string& svg, const std::string& prefix) {
  const std::size_t start = svg.find("<svg");
  if (start == std::string::npos) return "";
  const std::string body = svg.substr(start);
  std::string out;
  out.reserve(body.size() + 1024);
  static const char* const kMarkers[] = {"id=\"", "url(#", "href=\"#"};
  std::size_t i = 0;
  while (i < body.size()) {
    bool matched = false;
    for (const char* marker : kMarkers) {
      const std::size_t len = std::strlen(marker);
      if (body.compare(i, len, marker) == 0) {
        out.append(marker, len);
        out += prefix + "-";
        i += len;
        matched = true;
        break;
      }
    }
    if (!matched) out += body[i++];
  }
  return out;
}

}  // namespace

std::map<std::string, std::string> RenderPlots(const std::vector<PlotSpec>& plots) {
  std::map<std::string, std::string> result;
  if (plots.empty()) return result;
  TempDir dir;
  std::ostringstream script;
  script << "set terminal svg size 900,420 noenhanced font 'sans,11' background rgb 'white'\n";
  for (const PlotSpec& p : plots) {
    if (result.count(p.id) > 0) throw std::logic_error("duplicate plot id " + p.id);
    result[p.id] = "";
    script << PlotCommands(p, dir.path());
  }
  const fs::path script_path = dir.path() / "plots.gp";
  const fs::path out_path = dir.path() / "gnuplot.out";
  WriteText(script_path, script.str());

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  std::string program = kGnuplot, script_arg = script_path.string();
  char* argv[] = {program.data(), script_arg.data(), nullptr};
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, kGnuplot, &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    throw std::runtime_error(std::string("cannot run ") + kGnuplot + " for the report plots (" +
                             std::strerror(rc) + "); scripts/setup installs gnuplot-nox");
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw std::runtime_error("waitpid on gnuplot failed: " + std::string(std::strerror(errno)));
  }
  const std::string output = ReadText(out_path);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    throw std::runtime_error(std::string(kGnuplot) + " failed (exit " + std::to_string(code) +
                             (code == 127 ? ": not found; scripts/setup installs gnuplot-nox" : "") +
                             ") drawing the report plots:\n" + output.substr(0, 2000));
  }
  for (auto& [id, svg] : result) {
    svg = InlineSvg(ReadText(dir.path() / (id + ".svg")), "svg-" + id);
    if (svg.empty()) throw std::runtime_error(std::string(kGnuplot) + " wrote no SVG for plot " + id + ":\n" + output.substr(0, 2000));
  }
  return result;
}

}  // namespace shc::report
