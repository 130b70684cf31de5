// shc campaign search SPEC: the [search] table of a spec flown (docs/adaptive.md §2): the worst
// case per stratum (NLopt DIRECT-L, then BOBYQA) or the boundary λ*(onset) per stratum and arm
// (bisection per seed, a band over k seeds). Every flight is listed with its origin (design
// "search", stratum, iteration, point) and the `shc fly` command that replays it bit for bit.
//
// Exit codes: 0 done; 2 bad input (no [search] table, a broken rule of it), nothing written.

#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/campaign/record_json.h"
#include "engine/campaign/search_run.h"
#include "engine/campaign/stopping.h"
#include "engine/cli/campaign_context.h"
#include "engine/cli/cli_common.h"
#include "engine/cli/search_plot.h"
#include "engine/model/state.h"

namespace shc::cli {
namespace {

using Json = nlohmann::json;

struct SearchOptions {
  std::string spec;
  int threads = 0;
  bool json = false;
  std::string output;
  bool output_given = false;
  std::string plot;
  bool plot_given = false;
};

Json PointJson(const campaign::SearchPoint& p) {
  return {{"actuator", model::ActuatorIndexName(p.actuator)}, {"lambda", p.lambda}, {"t_fault_s", p.onset_s},
          {"bias", p.bias}, {"seed", p.seed}};
}

Json FlightsJson(const std::vector<campaign::SearchFlight>& flights, const std::string& spec) {
  Json out = Json::array();
  for (const campaign::SearchFlight& f : flights) {
    out.push_back({{"design", "search"}, {"stratum", model::ActuatorIndexName(f.actuator)}, {"iteration", f.iteration},
                   {"point", PointJson(f.point)}, {"arm", f.arm},
                   {"outcome", FlightOutcomeName(f.record.outcome)},
                   {"survived", campaign::Survived(f.record)},
                   {"replay", campaign::ReplayCommand(spec, f.point, f.arm)},
                   {"record", campaign::FlightRecordToJson(f.record)}});
  }
  return out;
}

Json WorstCaseJson(const campaign::SearchSpec& s, const campaign::WorstCaseResult& w, const std::string& spec) {
  Json x = Json::object();
  for (std::size_t i = 0; i < w.coordinates.size(); ++i) x[w.coordinates[i]] = w.optimum.x[i];
  Json replays = Json::array();
  for (std::int64_t j = 0; j < s.seeds; ++j) {
    campaign::SearchPoint p = w.worst;
    p.seed = w.flights.empty() ? p.seed : w.flights[static_cast<std::size_t>(j) * (s.versus.empty() ? 1 : 2)].point.seed;
    replays.push_back(campaign::ReplayCommand(spec, p, s.arm));
    if (!s.versus.empty()) replays.push_back(campaign::ReplayCommand(spec, p, s.versus));
  }
  return {{"stratum", model::ActuatorIndexName(w.actuator)}, {"x", x}, {"value", w.optimum.value},
          {"evaluations", w.optimum.evaluations.size()}, {"flights", w.flights.size()},
          {"global_termination", w.optimum.global_termination}, {"local_termination", w.optimum.local_termination},
          {"replay", replays}};
}

Json BoundaryJson(const campaign::BoundaryResult& b) {
  Json seeds = Json::array();
  double lo = 1.0, hi = 0.0;
  bool any = false;
  for (std::size_t j = 0; j < b.per_seed.size(); ++j) {
    const campaign::BisectionResult& r = b.per_seed[j];
    Json one = {{"seed", b.seeds[j]}, {"bracketed", r.bracketed}, {"survives_low", r.survives_low},
                {"survives_high", r.survives_high}, {"flights", r.evaluations.size()}};
    one["lambda_star"] = r.bracketed ? Json(r.boundary) : Json();
    if (r.bracketed) {
      lo = std::min(lo, r.boundary);
      hi = std::max(hi, r.boundary);
      any = true;
    }
    seeds.push_back(one);
  }
  return {{"stratum", model::ActuatorIndexName(b.actuator)}, {"arm", b.arm}, {"t_fault_s", b.onset_s},
          {"per_seed", seeds}, {"band", any ? Json::array({lo, hi}) : Json()}};
}

void PrintWorstCase(const campaign::SearchSpec& s, const Json& w) {
  std::string x;
  for (const auto& [key, value] : w.at("x").items()) x += " " + key + "=" + std::to_string(value.get<double>());
  std::printf("worst case, stratum %s: %s %s(%s%s%s) = %.9g at%s; %zu evaluations, %zu flights (DIRECT-L: %s, local: %s)\n",
              w.at("stratum").get<std::string>().c_str(), s.maximise ? "max" : "min", s.objective.c_str(),
              s.arm.c_str(), s.versus.empty() ? "" : " - ", s.versus.c_str(), w.at("value").get<double>(),
              x.c_str(), w.at("evaluations").get<std::size_t>(), w.at("flights").get<std::size_t>(),
              w.at("global_termination").get<std::string>().c_str(), w.at("local_termination").get<std::string>().c_str());
  for (const Json& r : w.at("replay")) std::printf("  replay: %s\n", r.get<std::string>().c_str());
}

void PrintBoundary(double tolerance, const Json& b) {
  std::string seeds;
  for (const Json& one : b.at("per_seed")) {
    seeds += one.at("lambda_star").is_null() ? std::string(" (not bracketed)") : " " + std::to_string(one.at("lambda_star").get<double>());
  }
  const Json& band = b.at("band");
  std::printf("boundary, stratum %s, arm %s, onset %g s: lambda* per seed%s; band %s (tolerance %g)\n",
              b.at("stratum").get<std::string>().c_str(), b.at("arm").get<std::string>().c_str(),
              b.at("t_fault_s").get<double>(), seeds.c_str(),
              band.is_null() ? "none" : ("[" + std::to_string(band[0].get<double>()) + ", " +
                                         std::to_string(band[1].get<double>()) + "]").c_str(),
              tolerance);
}

void RunSearch(const SearchOptions& o) {
  const campaign::Campaign c = LoadOrThrow(o.spec);
  std::vector<io::OutputTarget> outputs;
  if (o.output_given) outputs.push_back({"-o", o.output});
  if (o.plot_given) outputs.push_back({"--plot", o.plot});
  CheckOutputsOrThrow(outputs, InputsOf(c));
  const campaign::SearchSpec& s = c.spec.adaptive.search;
  if (!s.present) throw InputError("search", "the spec has no [search] table (docs/adaptive.md)");
  if (o.plot_given && s.mode != campaign::SearchMode::kBoundary) {
    throw InputError("--plot", "draws a boundary: the spec's [search] mode must be \"boundary\"");
  }
  if (o.threads < 0 || o.threads > 1024) throw InputError("--threads", "must be in [0, 1024]");
  const FlightContext context = ContextOrThrow(c);
  const campaign::Design design = campaign::MakeDesign(c.spec);
  const campaign::SearchRunner runner(c, campaign::FlySearchFlight(c, design, context), o.threads);
  Json out;
  out["spec"] = o.spec;
  out["spec_hash"] = c.spec_hash;
  Json flights = Json::array();
  if (s.mode == campaign::SearchMode::kWorstCase) {
    out["mode"] = "worst_case";
    out["objective"] = s.objective;
    out["sense"] = s.maximise ? "max" : "min";
    out["worst_cases"] = Json::array();
    for (int actuator : s.actuators) {
      const campaign::WorstCaseResult w = runner.WorstCase(actuator);
      out["worst_cases"].push_back(WorstCaseJson(s, w, o.spec));
      for (Json& f : FlightsJson(w.flights, o.spec)) flights.push_back(std::move(f));
      if (!o.json) PrintWorstCase(s, out["worst_cases"].back());
    }
  } else {
    out["mode"] = "boundary";
    out["lambda_tolerance"] = s.lambda_tolerance;
    out["boundaries"] = Json::array();
    for (const campaign::BoundaryResult& b : runner.Boundaries()) {
      out["boundaries"].push_back(BoundaryJson(b));
      for (Json& f : FlightsJson(b.flights, o.spec)) flights.push_back(std::move(f));
      if (!o.json) PrintBoundary(s.lambda_tolerance, out["boundaries"].back());
    }
  }
  out["flights"] = std::move(flights);
  if (o.output_given) WriteOutput(o.output, out.dump(1) + "\n");
  if (o.plot_given) WriteBoundaryPlot(out, o.plot);
  if (o.json) std::printf("%s\n", out.dump(2).c_str());
  std::fprintf(stderr, "%s: %zu search flights%s\n", o.spec.c_str(), out["flights"].size(),
               o.output_given ? (", every one with its origin and replay command in " + o.output).c_str() : "");
}

}  // namespace

void RegisterSearchCommands(CLI::App& app) {
  const std::vector<CLI::App*> found =
      app.get_subcommands([](CLI::App* sub) { return sub->get_name() == "campaign"; });
  if (found.empty()) return;  // registered after RegisterCampaignRunCommand
  auto o = std::make_shared<SearchOptions>();
  CLI::App* cmd = found.front()->add_subcommand(
      "search", "Worst-case or boundary search of a spec's [search] table (docs/adaptive.md). Exit 0 done, 2 bad input");
  cmd->add_option("spec", o->spec, "Campaign spec (TOML) with a [search] table")->required();
  cmd->add_option("--threads", o->threads, "Worker threads (0: all cores); results do not depend on it")->default_val(0);
  cmd->add_flag("--json", o->json, "Print the whole result (every flight with its origin) as JSON");
  cmd->add_option("-o,--output", o->output, "Write the whole result as JSON to FILE")
      ->each([o](const std::string&) { o->output_given = true; });
  cmd->add_option("--plot", o->plot, "Draw the boundary lambda*(onset) per actuator and arm as SVG (gnuplot)")
      ->each([o](const std::string&) { o->plot_given = true; });
  cmd->callback([o] { RunSearch(*o); });
}

}  // namespace shc::cli
