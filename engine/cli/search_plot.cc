#include "engine/cli/search_plot.h"

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <vector>

#include "engine/cli/cli_common.h"
#include "engine/io/atomic_file.h"

namespace shc::cli {
namespace {

std::string Quote(const std::string& s) { return "'" + s + "'"; }

}  // namespace

void WriteBoundaryPlot(const nlohmann::json& result, const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path dir = MakePlotDirectory("shc_search_plot", path);  // removed by RenderPlot
  // One data file per (actuator, arm): onset, λ* (band centre), band low, band high.
  std::map<std::string, std::set<std::string>> arms_of;
  for (const nlohmann::json& b : result.at("boundaries")) {
    const std::string actuator = b.at("stratum").get<std::string>(), arm = b.at("arm").get<std::string>();
    arms_of[actuator].insert(arm);
    if (b.at("band").is_null()) continue;
    std::ofstream data(dir / (actuator + "_" + arm + ".dat"), std::ios::app);
    data.precision(9);
    const double lo = b.at("band")[0].get<double>(), hi = b.at("band")[1].get<double>();
    data << b.at("t_fault_s").get<double>() << ' ' << 0.5 * (lo + hi) << ' ' << lo << ' ' << hi << '\n';
  }
  std::ostringstream g;
  g << "set terminal svg size 700," << 350 * std::max<std::size_t>(1, arms_of.size()) << " dynamic noenhanced font 'sans,11'\n"
    << "set output " << Quote((dir / "plot.svg").string()) << "\n"
    << "set multiplot layout " << std::max<std::size_t>(1, arms_of.size()) << ",1 title "
    << Quote("recoverability boundary lambda*(onset), band over seeds") << "\n"
    << "set grid\nset key outside top right\nset xlabel 'fault onset [s]'\nset ylabel 'lambda'\nset yrange [0:1]\n";
  for (const auto& [actuator, arms] : arms_of) {
    g << "set title " << Quote(actuator + " servo") << "\nplot ";
    bool first = true;
    for (const std::string& arm : arms) {
      const fs::path file = dir / (actuator + "_" + arm + ".dat");
      if (!fs::exists(file, ec)) continue;
      g << (first ? "" : ", ") << Quote(file.string()) << " u 1:2:3:4 w yerrorlines t " << Quote(arm);
      first = false;
    }
    if (first) g << "NaN t 'no boundary bracketed'";
    g << "\n";
  }
  g << "unset multiplot\n";
  RenderPlot(dir, g.str(), path);
}

}  // namespace shc::cli
