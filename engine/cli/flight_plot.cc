#include "engine/cli/flight_plot.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>
#include <vector>

#include "engine/cli/cli_common.h"
#include "engine/io/atomic_file.h"
#include "engine/planning/ellipsoid.h"

namespace shc::cli {
namespace {

// Points per reachable-set outline: a 64-gon is within cos(π/64) = 0.9988 of the ellipse.
constexpr int kOutlinePoints = 64;

std::string Quote(const std::string& s) { return "'" + s + "'"; }

}  // namespace

void WriteFlightPlot(const FlightResult& result, const Scene& scene, double threshold, const std::string& path) {
  if (result.trace.empty()) throw InputError("--plot", "the flight has no trace to plot");
  namespace fs = std::filesystem;
  const fs::path dir = MakePlotDirectory("shc_plot", path);  // removed by RenderPlot
  {
    std::ofstream data(dir / "trace.dat");
    data.precision(9);
    for (const TraceRow& r : result.trace) {
      data << r.t << ' ' << r.position(0) << ' ' << r.position(1) << ' ' << r.position(2) << ' ' << r.reference(0)
           << ' ' << r.reference(1) << ' ' << r.reference(2) << ' ' << std::max(r.wssr, 1e-3) << ' '
           << std::max(r.isolation_residual[0], 1e-12) << ' ' << std::max(r.isolation_residual[1], 1e-12) << ' '
           << std::max(r.isolation_residual[2], 1e-12) << ' ' << std::max(r.isolation_residual[3], 1e-12) << ' '
           << r.lambda_hat << '\n';
    }
    std::ofstream nodes(dir / "nodes.dat");
    for (const Vector3d& n : scene.path) nodes << n(0) << ' ' << n(1) << ' ' << n(2) << '\n';
  }
  // Reachable-set slices of each plan, projected on each plane: reach<plan>_<i><j>.dat, one closed
  // outline per reference, outlines separated by blank lines (separate gnuplot curves).
  bool has_plan[2] = {false, false};
  for (const PlannedSet& set : result.sets) {
    const int plan = set.plan > 0 ? 1 : 0;
    has_plan[plan] = true;
    for (const auto& [i, j] : {std::pair{0, 1}, std::pair{0, 2}, std::pair{1, 2}}) {
      std::ofstream out(dir / ("reach" + std::to_string(plan) + "_" + std::to_string(i) + std::to_string(j) + ".dat"),
                        std::ios::app);
      out.precision(9);
      const std::vector<Eigen::Vector2d> outline =
          planning::ProjectionOutline(planning::Ellipsoid{set.centre, set.reachable_shape}, i, j, kOutlinePoints);
      for (const Eigen::Vector2d& q : outline) out << q(0) << ' ' << q(1) << '\n';
      out << outline.front()(0) << ' ' << outline.front()(1) << "\n\n";
    }
  }
  std::ostringstream g;
  g << "set terminal svg size 1200,1300 dynamic noenhanced font 'sans,11'\n"
    << "set output " << Quote((dir / "plot.svg").string()) << "\n"
    << "set multiplot layout 3,2 title " << Quote("flight " + std::to_string(result.record.flight_index) + ", arm " +
                                                  result.record.arm + ", outcome " +
                                                  FlightOutcomeName(result.record.outcome)) << "\n"
    << "set grid\nset key outside top right\n"
    << "set title 'WSSR (seed Fig. 7)'\nset xlabel 't [s]'\nset logscale y\n"
    << "plot " << Quote((dir / "trace.dat").string()) << " u 1:8 w l t 'WSSR', " << threshold
    << " w l dt 2 t 'threshold'\n"
    << "set title 'isolation residuals (Fig. 8)'\n"
    << "plot for [i=9:12] " << Quote((dir / "trace.dat").string())
    << " u 1:i w l t word('left right back tail', i-8)\n"
    << "unset logscale y\nset title 'identified effectiveness (Fig. 9)'\nset yrange [0:1.2]\n"
    << "plot " << Quote((dir / "trace.dat").string()) << " u 1:13 w l t 'lambda hat'\n"
    << "set autoscale y\n";
  // Trace columns: 2-4 position, 5-7 reference; nodes.dat columns 1-3.
  struct Plane { int x, y; const char* name; };
  for (const Plane& plane : {Plane{2, 3, "x-y (north-east)"}, Plane{2, 4, "x-z (north-down)"},
                             Plane{3, 4, "y-z (east-down)"}}) {
    g << "set title " << Quote(std::string("path, ") + plane.name + " (Figs. 11-14)") << "\n"
      << "set xlabel ''\nunset object\nset size ratio -1\n";  // equal axes: the sets keep their shape
    int k = 1;
    for (const SphereObstacle& o : scene.obstacles) {
      g << "set object " << k++ << " circle at " << o.center(plane.x - 2) << "," << o.center(plane.y - 2)
        << " size " << o.radius_m << " fc rgb 'red' fs transparent solid 0.3\n";
    }
    g << "plot " << Quote((dir / "trace.dat").string()) << " u " << plane.x << ":" << plane.y
      << " w l t 'trajectory', '' u " << plane.x + 3 << ":" << plane.y + 3 << " w p pt 3 t 'references', "
      << Quote((dir / "nodes.dat").string()) << " u " << plane.x - 1 << ":" << plane.y - 1
      << " w lp pt 7 dt 3 t 'path'";
    const std::string ij = std::to_string(plane.x - 2) + std::to_string(plane.y - 2);
    const char* labels[2] = {"reachable sets (plan)", "reachable sets (after reconfiguration)"};
    const char* colours[2] = {"#4477aa", "#ee7733"};
    for (int plan = 0; plan < 2; ++plan) {
      if (!has_plan[plan]) continue;
      g << ", " << Quote((dir / ("reach" + std::to_string(plan) + "_" + ij + ".dat")).string()) << " u 1:2 w l lw 0.6 lc rgb "
        << Quote(colours[plan]) << " t " << Quote(labels[plan]);
    }
    g << "\n";
  }
  g << "unset multiplot\n";
  RenderPlot(dir, g.str(), path);
}

}  // namespace shc::cli
