#include "analysis/report/format.h"
#include "analysis/report/survival.h"

#include <cstdio>
#include <string>

#include "analysis/report/database.h"

namespace shc::report {
namespace {

using nlohmann::json;

constexpr const char* kNotMeasured = "not measured";

std::string Printf(const char* format, double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, v);
  return buffer;
}

std::string Str(const json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_null()) return kNotMeasured;
  if (v.is_number_integer() || v.is_number_unsigned()) return v.dump();
  return FormatValue(v);
}

const std::vector<std::string> kProportionHeader = {"", "k/n", "p", "Wilson 95 %",
                                                    "Clopper-Pearson 95 %"};

std::vector<std::string> ProportionRow(const std::string& label, const json& p) {
  return {label, FormatCount(p), FormatProbability(p.at("p")), FormatInterval(p.at("wilson_95")),
          FormatInterval(p.at("clopper_pearson_95"))};
}

// "0.9500 [0.9351, 0.9616]"
std::string ShortProportion(const json& p) {
  if (p.at("p").is_null()) return kNotMeasured;
  return FormatProbability(p.at("p")) + " " + FormatInterval(p.at("wilson_95"));
}

Block Text(std::string text) {
  Block b;
  b.kind = Block::Kind::kText;
  b.text = std::move(text);
  return b;
}

Block TableBlock(Table table) {
  Block b;
  b.kind = Block::Kind::kTable;
  b.table = std::move(table);
  return b;
}

Block PlotBlock(PlotSpec plot) {
  Block b;
  b.kind = Block::Kind::kPlot;
  b.plot = std::move(plot);
  return b;
}

std::string Prefix(const json& report, const json& campaign) {
  return report.at("campaigns").size() > 1 ? "campaign " + Str(campaign.at("name")) + ": " : "";
}

std::string Bin(const json& edges) {
  if (!edges.is_array() || edges.size() != 2) return "?";
  return "[" + FormatValue(edges.at(0)) + ", " + FormatValue(edges.at(1)) + ")";
}

std::string DistributionWilks(const json& d) {
  if (d.at("wilks_95_95").is_null()) return d.at("n").get<std::uint64_t>() == 0 ? kNotMeasured : "N < 59";
  return FormatValue(d.at("wilks_95_95").at("value")) + " (X(" + d.at("wilks_95_95").at("order").dump() + "))";
}

std::vector<std::string> DistributionRow(const std::string& label, const json& d) {
  return {label,
          d.at("n").dump(),
          FormatValue(d.at("min")),
          FormatValue(d.at("median")),
          FormatValue(d.at("p95")),
          FormatValue(d.at("max")),
          FormatValue(d.at("mean")),
          DistributionWilks(d)};
}
const std::vector<std::string> kDistributionHeader = {
    "", "N", "min", "median", "p95", "max", "mean", "Wilks 95 %/95 % upper bound of p95"};

std::string Id(std::string s) {
  for (char& c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9');
    if (c >= 'A' && c <= 'Z') {
      c = static_cast<char>(c - 'A' + 'a');
    } else if (!ok) {
      c = '-';
    }
  }
  return s;
}

// A plot with its id, kind, title and axis labels (the other fields at their defaults).
PlotSpec MakePlot(std::string id, PlotSpec::Kind kind, std::string title, std::string x_label, std::string y_label) {
  PlotSpec plot;
  plot.id = std::move(id);
  plot.kind = kind;
  plot.title = std::move(title);
  plot.x_label = std::move(x_label);
  plot.y_label = std::move(y_label);
  return plot;
}

PlotSeries ConvergenceSeries(const std::string& title, const json& points) {
  PlotSeries s;
  s.title = title;
  for (const json& p : points) {
    s.x.push_back(p.at("n").get<double>());
    s.y.push_back(p.at("p").get<double>());
    s.lower.push_back(p.at("wilson_95").at(0).get<double>());
    s.upper.push_back(p.at("wilson_95").at(1).get<double>());
  }
  return s;
}

}  // namespace

std::string FormatProbability(const json& value) {
  if (value.is_null()) return kNotMeasured;
  return Printf("%.4f", value.get<double>());
}

std::string FormatInterval(const json& interval) {
  if (interval.is_null()) return kNotMeasured;
  return "[" + Printf("%.4f", interval.at(0).get<double>()) + ", " + Printf("%.4f", interval.at(1).get<double>()) + "]";
}

std::string FormatValue(const json& value) {
  if (value.is_null()) return kNotMeasured;
  if (value.is_number_integer() || value.is_number_unsigned()) return value.dump();
  return Printf("%.4g", value.get<double>());
}

std::string FormatCount(const json& proportion) {
  return proportion.at("k").dump() + "/" + proportion.at("n").dump();
}

namespace {

// A per-arm table of proportions, `rows` listing (label, key path).
void ProportionTables(const json& report, Section* x, const std::string& what,
                      const std::vector<std::pair<std::string, std::vector<std::string>>>& rows) {
  for (const json& c : report.at("campaigns")) {
    Table t{Prefix(report, c) + what, kProportionHeader, {}};
    t.header[0] = "arm: rate";
    for (const json& a : c.at("arms")) {
      for (const auto& [label, path] : rows) {
        const json* p = &a;
        for (const std::string& key : path) p = &p->at(key);
        t.rows.push_back(ProportionRow(Str(a.at("name")) + ": " + label, *p));
      }
    }
    x->blocks.push_back(TableBlock(t));
  }
}

void LayoutSummary(const json& report, Section* x) {
  const json& campaigns = report.at("campaigns");
  x->blocks.push_back(Text("Database " + Str(report.at("database").at("path")) + " (schema version " +
                          report.at("database").at("schema_version").dump() + "), report by " +
                          Str(report.at("generator")) + ". Every proportion is k of n with the "
                          "two-sided 95 % Wilson and Clopper-Pearson intervals; \"not measured\" "
                          "means n = 0. Safe = reached_goal; survive and mission: docs/outcomes.md (section "
                          "survival has both intervals)."));
  for (std::size_t ci = 0; ci < campaigns.size(); ++ci) {
    const json& c = campaigns.at(ci);
    Table id{"Campaign " + Str(c.at("name")), {"field", "value"}, {}};
    for (const char* key : {"name", "spec_hash", "seed_hex", "engine_version", "git_sha", "model_hash",
                            "lnn_hash", "created_at", "planned_flights", "stored_flights", "stored_rows"}) {
      id.rows.push_back({key, Str(c.at(key))});
    }
    x->blocks.push_back(TableBlock(id));
    Table headline{Prefix(report, c) + "Headline rates per arm (p [Wilson 95 %])",
                   {"arm", "flights", "faulty", "fault-free", "P(detect)", "P(false alarm)",
                    "P(isolation)", "P(safe)", "P(survive)", "P(mission)"},
                   {}};
    // report["survival"] (survival.h) has one entry per campaign, in this order; absent when the
    // document was computed without it (ComputeReport alone).
    const json* survival_arms = report.contains("survival") ? &report.at("survival").at(ci).at("arms") : nullptr;
    for (const json& a : c.at("arms")) {
      std::string survive = kNotMeasured, mission = kNotMeasured;
      for (const json& sa : survival_arms != nullptr ? *survival_arms : json::array()) {
        if (sa.at("name") != a.at("name")) continue;
        survive = ShortProportion(sa.at("p_survive"));
        mission = ShortProportion(sa.at("p_mission"));
      }
      headline.rows.push_back({Str(a.at("name")), a.at("flights").dump(), a.at("faulty_flights").dump(),
                               a.at("fault_free_flights").dump(), ShortProportion(a.at("p_detect")),
                               ShortProportion(a.at("p_false_alarm")), ShortProportion(a.at("p_isolation")),
                               ShortProportion(a.at("outcomes").at("reached_goal")), survive, mission});
    }
    x->blocks.push_back(TableBlock(headline));
  }
}

void LayoutDetection(const json& report, Section* x) {
  x->blocks.push_back(Text("P(detect) = detected faulty flights / faulty flights (v_detection); "
                           "P(missed) = faulty flights never detected / faulty flights."));
  ProportionTables(report, x, "Detection", {{"P(detect)", {"p_detect"}}, {"P(missed)", {"p_missed"}}});
}

void LayoutFalseAlarm(const json& report, Section* x) {
  const json& campaigns = report.at("campaigns");
  x->blocks.push_back(Text("P(false alarm) per flight = fault-free flights with an alarm / fault-free "
                           "flights; per flight hour = alarms in fault-free flights / their flight "
                           "hours (Garwood exact Poisson interval). Without fault-free flights both "
                           "are not measured. The last table counts alarms before onset over all "
                           "flights (faulty flights contribute their pre-onset time)."));
  ProportionTables(report, x, "False alarms per fault-free flight", {{"P(false alarm)", {"p_false_alarm"}}});
  for (const json& c : campaigns) {
    for (const char* which : {"false_alarm_per_hour", "pre_onset_alarms_all_flights"}) {
      const bool all = std::string(which) != "false_alarm_per_hour";
      Table t{Prefix(report, c) + (all ? "Pre-onset alarms, all flights, per flight hour"
                                       : "False alarms per flight hour (fault-free flights)"),
              {"arm", "alarms", "exposure [h]", "rate [1/h]", "Garwood 95 %", "upper 95 %"},
              {}};
      for (const json& a : c.at("arms")) {
        const json& r = all ? a.at(which).at("rate") : a.at(which);
        t.rows.push_back({Str(a.at("name")), r.at("count").dump(), FormatValue(r.at("exposure_h")),
                          FormatValue(r.at("per_hour")),
                          r.at("garwood_95").is_null() ? kNotMeasured
                                                    : "[" + FormatValue(r.at("garwood_95").at(0)) + ", " +
                                                          FormatValue(r.at("garwood_95").at(1)) + "]",
                          FormatValue(r.at("upper_95"))});
      }
      x->blocks.push_back(TableBlock(t));
    }
    ProportionTables(report, x, "Flights with a pre-onset alarm, all flights",
                      {{"P(pre-onset alarm)", {"pre_onset_alarms_all_flights", "flights"}}});
  }
}

void LayoutIsolation(const json& report, Section* x) {
  x->blocks.push_back(Text("Isolation accuracy = faulty flights whose isolated actuator is the "
                           "faulty one / faulty flights (v_isolation); also among detected flights, "
                           "and the share isolated to a wrong actuator."));
  ProportionTables(report, x, "Isolation",
                    {{"P(correct isolation)", {"p_isolation"}},
                     {"P(correct isolation | detected)", {"p_isolation_given_detected"}},
                     {"P(wrong isolation)", {"p_wrong_isolation"}}});
}

void LayoutConfusion(const json& report, Section* x) {
  const json& campaigns = report.at("campaigns");
  x->blocks.push_back(Text("Rows: true faulty actuator; columns: isolated actuator (none = nothing "
                           "isolated). Cell: flights, row share p [Wilson 95 %]."));
  for (const json& c : campaigns) {
    for (const json& a : c.at("arms")) {
      const json& m = a.at("confusion");
      Table t{Prefix(report, c) + "arm " + Str(a.at("name")), {"true \\ isolated"}, {}};
      for (const json& name : m.at("isolated_actuators")) t.header.push_back(Str(name));
      for (std::size_t r = 0; r < m.at("true_actuators").size(); ++r) {
        std::vector<std::string> row{Str(m.at("true_actuators").at(r))};
        for (std::size_t k = 0; k < m.at("isolated_actuators").size(); ++k) {
          row.push_back(m.at("counts").at(r).at(k).dump() + " (" +
                        ShortProportion(m.at("row_proportions").at(r).at(k)) + ")");
        }
        t.rows.push_back(row);
      }
      x->blocks.push_back(TableBlock(t));
    }
  }
}

void LayoutOutcomes(const json& report, Section* x) {
  const json& campaigns = report.at("campaigns");
  x->blocks.push_back(Text("Share of the arm's flights ending in each outcome (v_outcomes)."));
  for (const json& c : campaigns) {
    Table t{Prefix(report, c) + "Outcomes", kProportionHeader, {}};
    t.header[0] = "arm: outcome";
    for (const json& a : c.at("arms")) {
      for (const char* name : kOutcomeNames) {
        t.rows.push_back(ProportionRow(Str(a.at("name")) + ": " + name, a.at("outcomes").at(name)));
      }
    }
    x->blocks.push_back(TableBlock(t));
  }
}

void LayoutConditionalSafety(const json& report, Section* x) {
  x->blocks.push_back(Text("P(safe | detected) and P(safe | missed) over faulty flights; P(safe) of "
                           "fault-free flights for reference."));
  ProportionTables(report, x, "Safety given detection",
                    {{"P(safe | detected)", {"p_safe_given_detected"}},
                     {"P(safe | missed)", {"p_safe_given_missed"}},
                     {"P(safe | fault-free)", {"p_safe_fault_free"}}});
}

void LayoutDelay(const json& report, Section* x) {
  const json& campaigns = report.at("campaigns");
  x->blocks.push_back(Text("t_detect - t_fault [s] of detected faulty flights (v_detection_delay). "
                           "Type-7 quantiles; the Wilks column is the smallest order statistic that "
                           "bounds the 0.95 quantile from above with 95 % confidence (needs N >= 59)."));
  for (const json& c : campaigns) {
    Table t{Prefix(report, c) + "Detection delay [s]", kDistributionHeader, {}};
    for (const json& a : c.at("arms")) t.rows.push_back(DistributionRow(Str(a.at("name")), a.at("detection_delay_s")));
    x->blocks.push_back(TableBlock(t));
  }
}

void LayoutIdentification(const json& report, Section* x) {
  const json& campaigns = report.at("campaigns");
  x->blocks.push_back(Text("lambda_hat - lambda and bias_hat - bias of faulty flights where both are "
                           "known (signed and absolute)."));
  for (const json& c : campaigns) {
    Table t{Prefix(report, c) + "Identification errors", kDistributionHeader, {}};
    for (const json& a : c.at("arms")) {
      const std::string arm = Str(a.at("name"));
      t.rows.push_back(DistributionRow(arm + ": lambda error", a.at("lambda_error").at("signed")));
      t.rows.push_back(DistributionRow(arm + ": |lambda error|", a.at("lambda_error").at("abs")));
      t.rows.push_back(DistributionRow(arm + ": bias error", a.at("bias_error").at("signed")));
      t.rows.push_back(DistributionRow(arm + ": |bias error|", a.at("bias_error").at("abs")));
    }
    x->blocks.push_back(TableBlock(t));
  }
}

void LayoutDeadline(const json& report, Section* x) {
  const json& campaigns = report.at("campaigns");
  x->blocks.push_back(Text("P(safe) of detected faulty flights per detection-delay bin, and "
                           "cumulatively for delay below the bin's upper edge; the delay beyond "
                           "which P(safe) falls is the detection deadline the FTC can afford."));
  for (const json& c : campaigns) {
    PlotSpec plot = MakePlot(Id("deadline-c" + c.at("id").dump()), PlotSpec::Kind::kErrorBars,
                             Prefix(report, c) + "P(safe) per detection-delay bin (Wilson 95 %)",
                             "detection delay bin [s]", "P(safe)");
    plot.unit_y = true;
    bool have_categories = false;
    for (const json& a : c.at("arms")) {
      Table t{Prefix(report, c) + "arm " + Str(a.at("name")), kProportionHeader, {}};
      t.header[0] = "delay bin [s]";
      t.header.push_back("cumulative P(safe)");
      PlotSeries series;
      series.title = Str(a.at("name"));
      int i = 0;
      for (const json& b : a.at("deadline").at("bins")) {
        const std::string label = "[" + FormatValue(b.at("lower_s")) + ", " +
                                  (b.at("upper_s").is_null() ? std::string("inf") : FormatValue(b.at("upper_s"))) + ")";
        if (!have_categories) plot.x_categories.push_back(label);
        std::vector<std::string> row = ProportionRow(label, b.at("p_safe"));
        row.push_back(ShortProportion(b.at("p_safe_cumulative")));
        t.rows.push_back(row);
        if (!b.at("p_safe").at("p").is_null()) {
          series.x.push_back(i);
          series.y.push_back(b.at("p_safe").at("p").get<double>());
          series.lower.push_back(b.at("p_safe").at("wilson_95").at(0).get<double>());
          series.upper.push_back(b.at("p_safe").at("wilson_95").at(1).get<double>());
        }
        ++i;
      }
      have_categories = true;
      std::vector<std::string> missed = ProportionRow("missed", a.at("deadline").at("missed"));
      missed.push_back("");
      t.rows.push_back(missed);
      if (!series.x.empty()) plot.series.push_back(series);
      x->blocks.push_back(TableBlock(t));
    }
    if (!plot.series.empty()) x->blocks.push_back(PlotBlock(plot));
  }
}

void LayoutRecoverability(const json& report, Section* x) {
  const json& campaigns = report.at("campaigns");
  x->blocks.push_back(Text("P(safe) of faulty flights per actuator over remaining effectiveness "
                           "lambda (rows) and fault time (columns); cells show k/n."));
  for (const json& c : campaigns) {
    const json& le = c.at("bins").at("lambda_edges");
    const json& te = c.at("bins").at("fault_time_edges_s");
    std::vector<std::string> lambda_labels, time_labels;
    for (std::size_t i = 0; i + 1 < le.size(); ++i) lambda_labels.push_back(Bin({le.at(i), le.at(i + 1)}));
    if (!lambda_labels.empty()) lambda_labels.back().back() = ']';  // the last λ bin is closed
    for (std::size_t i = 0; i + 1 < te.size(); ++i) time_labels.push_back(Bin({te.at(i), te.at(i + 1)}));
    if (time_labels.empty()) {
      x->blocks.push_back(Text(Prefix(report, c) + "no faulty flight with a fault time: no map."));
      continue;
    }
    for (const json& a : c.at("arms")) {
      x->blocks.push_back(Text(Prefix(report, c) + "arm " + Str(a.at("name")) + " (unbinned faulty flights: " +
                              a.at("recoverability").at("unbinned_faulty_flights").dump() + ")"));
      for (const json& m : a.at("recoverability").at("maps")) {
        Table t{Prefix(report, c) + "arm " + Str(a.at("name")) + ", actuator " + Str(m.at("actuator")) +
                    ": P(safe), k/n",
                {"lambda \\ t_fault [s]"},
                {}};
        for (const std::string& l : time_labels) t.header.push_back(l);
        PlotSpec plot = MakePlot(
            Id("recoverability-c" + c.at("id").dump() + "-" + Str(a.at("name")) + "-" + Str(m.at("actuator"))),
            PlotSpec::Kind::kHeatmap,
            Prefix(report, c) + "arm " + Str(a.at("name")) + ", " + Str(m.at("actuator")) + " actuator: P(safe)",
            "fault time [s]", "lambda");
        plot.x_categories = time_labels;
        plot.y_categories = lambda_labels;
        bool any = false;
        for (std::size_t l = 0; l < m.at("p_safe").size(); ++l) {
          std::vector<std::string> row{lambda_labels[l]};
          std::vector<std::optional<double>> cells;
          std::vector<std::string> texts;
          for (const json& p : m.at("p_safe").at(l)) {
            row.push_back(p.at("p").is_null() ? "n = 0" : FormatCount(p) + " " + FormatProbability(p.at("p")));
            cells.push_back(p.at("p").is_null() ? std::nullopt : std::optional<double>(p.at("p").get<double>()));
            texts.push_back(FormatCount(p));
            any = any || !p.at("p").is_null();
          }
          t.rows.push_back(row);
          plot.cells.push_back(cells);
          plot.cell_text.push_back(texts);
        }
        x->blocks.push_back(TableBlock(t));
        if (any) x->blocks.push_back(PlotBlock(plot));
      }
    }
  }
}

void LayoutStratified(const json& report, Section* x) {
  const json& campaigns = report.at("campaigns");
  x->blocks.push_back(Text("Per stratum actuator x lambda bin x fault-time bin: N, and P(detect), "
                           "P(correct isolation), P(safe) with Wilson 95 %. Strata with N = 0 are "
                           "omitted here (they are in the JSON with null rates)."));
  for (const json& c : campaigns) {
    for (const json& a : c.at("arms")) {
      Table t{Prefix(report, c) + "arm " + Str(a.at("name")),
              {"actuator", "lambda bin", "fault-time bin [s]", "N", "P(detect)", "P(isolation)", "P(safe)"},
              {}};
      int empty = 0;
      for (const json& st : a.at("stratified")) {
        if (st.at("n").get<std::uint64_t>() == 0) {
          ++empty;
          continue;
        }
        t.rows.push_back({Str(st.at("actuator")), Bin(st.at("lambda_bin")), Bin(st.at("fault_time_bin_s")),
                          st.at("n").dump(), ShortProportion(st.at("p_detect")),
                          ShortProportion(st.at("p_isolation")), ShortProportion(st.at("p_safe"))});
      }
      t.caption += " (" + std::to_string(empty) + " empty strata omitted)";
      x->blocks.push_back(TableBlock(t));
    }
  }
}

void LayoutWorldStrata(const json& report, Section* x) {
  const json& campaigns = report.at("campaigns");
  x->blocks.push_back(Text("Per bin of the flight's steady wind speed and of its turbulence intensity W20 "
                           "(0 = no turbulence; light 7.7, moderate 15.4, severe 23.2 m/s): N, P(detect) "
                           "of the faulty flights, P(false alarm) of the fault-free flights and P(safe) of "
                           "all flights, Wilson 95 %. Still-air flights are in the first bins."));
  for (const json& c : campaigns) {
    for (const json& a : c.at("arms")) {
      for (const char* key : {"wind_speed_m_s", "w20_m_s"}) {
        const bool wind = std::string(key) == "wind_speed_m_s";
        Table t{Prefix(report, c) + "arm " + Str(a.at("name")) + (wind ? ": steady wind speed" : ": turbulence W20"),
                {wind ? "wind [m/s]" : "W20 [m/s]", "N", "P(detect)", "P(false alarm)", "P(safe)"},
                {}};
        for (const json& b : a.at("world_strata").at(key)) {
          const std::string upper = b.at("upper").is_null() ? std::string("inf") : FormatValue(b.at("upper"));
          t.rows.push_back({"[" + FormatValue(b.at("lower")) + ", " + upper + ")", b.at("n").dump(),
                            ShortProportion(b.at("p_detect")), ShortProportion(b.at("p_false_alarm")),
                            ShortProportion(b.at("p_safe"))});
        }
        x->blocks.push_back(TableBlock(t));
      }
    }
  }
}

void LayoutPaired(const json& report, Section* x) {
  const json& campaigns = report.at("campaigns");
  x->blocks.push_back(Text("Pairs are the same flight_index flown in two arms (common random "
                           "numbers). Exact McNemar test on the discordant pairs (two-sided p); "
                           "difference P(safe, first) - P(safe, second) with Newcombe's paired 95 % "
                           "interval."));
  for (const json& c : campaigns) {
    Table t{Prefix(report, c) + "Paired P(safe)",
            {"first", "second", "pairs", "both safe", "only first", "only second", "neither",
             "P(safe) first", "P(safe) second", "difference [Newcombe 95 %]", "McNemar exact p"},
            {}};
    for (const json& p : c.at("paired")) {
      const std::string diff = p.at("difference").is_null()
                                   ? kNotMeasured
                                   : Printf("%.4f", p.at("difference").at("estimate").get<double>()) + " " +
                                         FormatInterval(p.at("difference").at("newcombe_95"));
      t.rows.push_back({Str(p.at("first")), Str(p.at("second")), p.at("pairs").dump(), p.at("both_safe").dump(),
                        p.at("only_first_safe").dump(), p.at("only_second_safe").dump(), p.at("neither_safe").dump(),
                        ShortProportion(p.at("p_safe_first")), ShortProportion(p.at("p_safe_second")), diff,
                        FormatValue(p.at("mcnemar_exact_p"))});
    }
    if (t.rows.empty()) {
      x->blocks.push_back(Text(Prefix(report, c) + "only one arm: nothing to pair."));
    } else {
      x->blocks.push_back(TableBlock(t));
    }
  }
}

void LayoutConvergence(const json& report, Section* x) {
  const json& campaigns = report.at("campaigns");
  x->blocks.push_back(Text("Running estimate after the first N flights in flight-index order, with "
                           "the Wilson 95 % band (log-spaced checkpoints)."));
  for (const json& c : campaigns) {
    Table t{Prefix(report, c) + "Final estimates", {"arm", "rate", "N", "p", "Wilson 95 % half-width"}, {}};
    for (const json& a : c.at("arms")) {
      PlotSpec plot =
          MakePlot(Id("convergence-c" + c.at("id").dump() + "-" + Str(a.at("name"))), PlotSpec::Kind::kLines,
                   Prefix(report, c) + "arm " + Str(a.at("name")) + ": running estimates (Wilson 95 % band)",
                   "flights N", "rate");
      plot.log_x = true;
      plot.unit_y = true;
      for (const char* rate : {"p_detect", "p_false_alarm", "p_safe"}) {
        const json& points = a.at("convergence").at(rate);
        if (points.empty()) {
          t.rows.push_back({Str(a.at("name")), rate, "0", kNotMeasured, kNotMeasured});
          continue;
        }
        plot.series.push_back(ConvergenceSeries(rate, points));
        const json& last = points.back();
        t.rows.push_back(
            {Str(a.at("name")), rate, last.at("n").dump(), FormatProbability(last.at("p")),
             Printf("%.4f",
                    (last.at("wilson_95").at(1).get<double>() - last.at("wilson_95").at(0).get<double>()) / 2)});
      }
      if (!plot.series.empty()) x->blocks.push_back(PlotBlock(plot));
    }
    x->blocks.push_back(TableBlock(t));
  }
}

void LayoutRoc(const json& report, Section* x) {
  const json& campaigns = report.at("campaigns");
  x->blocks.push_back(Text("Negatives: per-flight WSSR maximum before onset (whole flight if "
                           "fault-free), all flights; positives: WSSR maximum after onset, faulty "
                           "flights. A threshold alarms every flight whose maximum reaches it."));
  for (const json& c : campaigns) {
    PlotSpec plot =
        MakePlot(Id("roc-c" + c.at("id").dump()), PlotSpec::Kind::kLines,
                 Prefix(report, c) + "ROC of the WSSR threshold", "false-positive rate", "true-positive rate");
    plot.unit_x = true;
    plot.unit_y = true;
    Table t{Prefix(report, c) + "ROC", {"arm", "negatives", "positives", "distinct thresholds", "AUC"}, {}};
    for (const json& a : c.at("arms")) {
      const json& r = a.at("roc");
      t.rows.push_back({Str(a.at("name")), r.at("negatives").dump(), r.at("positives").dump(),
                        r.at("points_total").dump(), FormatValue(r.at("auc"))});
      if (r.at("auc").is_null()) continue;
      PlotSeries curve;
      curve.title = Str(a.at("name"));
      curve.x.push_back(0.0);
      curve.y.push_back(0.0);
      for (const json& p : r.at("points")) {
        curve.x.push_back(p.at("fpr").get<double>());
        curve.y.push_back(p.at("tpr").get<double>());
      }
      plot.series.push_back(curve);
    }
    x->blocks.push_back(TableBlock(t));
    if (!plot.series.empty()) x->blocks.push_back(PlotBlock(plot));
  }
}

void LayoutZeroFailure(const json& report, Section* x) {
  const json& campaigns = report.at("campaigns");
  x->blocks.push_back(Text("For every failure-like rate with no event: the one-sided 95 % upper "
                           "bound 1 - 0.05^(1/n) (Clopper-Pearson for k = 0)."));
  for (const json& c : campaigns) {
    Table t{Prefix(report, c) + "Zero-failure bounds", {"arm", "rate", "n", "upper 95 %", "statement"}, {}};
    for (const json& z : c.at("zero_failure")) {
      t.rows.push_back({Str(z.at("arm")), Str(z.at("metric")), z.at("n").dump(),
                        Printf("%.4g", z.at("upper_95").get<double>()), Str(z.at("statement"))});
    }
    if (t.rows.empty()) {
      x->blocks.push_back(Text(Prefix(report, c) + "no failure-like rate without events."));
    } else {
      x->blocks.push_back(TableBlock(t));
    }
    const json& needed = c.at("zero_failure_runs_needed_95");
    x->blocks.push_back(Text("Flights needed for 0 failures to show p <= 1e-2 / 1e-3 / 1e-4 at 95 %: " +
                            needed.at("1e-2").dump() + " / " + needed.at("1e-3").dump() + " / " +
                            needed.at("1e-4").dump() + "."));
  }
}

void LayoutGates(const json& report, Section* x) {
  if (!report.contains("gates") || report.at("gates").is_null()) {
    x->blocks.push_back(Text("No gates were required (shc report --require FILE)."));
  } else {
    const json& gates = report.at("gates");
    x->blocks.push_back(Text(std::string("Gates from ") + Str(gates.at("file")) + ": " +
                            (gates.at("passed").get<bool>() ? "all passed." : "FAILED.")));
    Table t{"Gate results", {"gate", "where", "campaign", "arm", "value", "result", "note"}, {}};
    for (const json& g : gates.at("results")) {
      t.rows.push_back({Str(g.at("gate")), Str(g.at("location")), Str(g.at("campaign")), Str(g.at("arm")),
                        FormatValue(g.at("value")), g.at("passed").get<bool>() ? "pass" : "FAIL", Str(g.at("note"))});
    }
    x->blocks.push_back(TableBlock(t));
  }
}

// The report's sections in document order: one line each. A new section is a function
// `void LayoutX(const json& report, Section* x)` (here, or in a file of its own with its
// declaration in format.h) and one line here; its id is then in SectionIds().
struct SectionLayout {
  const char* id;  ///< HTML element id and Markdown anchor, [a-z-]
  const char* title;
  void (*layout)(const json& report, Section* x);
};
const SectionLayout kSections[] = {
    {"summary", "Summary", &LayoutSummary},
    {"survival", "Survival and mission success", &LayoutSurvival},  // survival.h
    {"discordant", "Discordant survival pairs", &LayoutDiscordant},
    {"detection", "Detection", &LayoutDetection},
    {"false-alarm", "False alarms", &LayoutFalseAlarm},
    {"isolation", "Isolation", &LayoutIsolation},
    {"confusion", "Isolation confusion matrix", &LayoutConfusion},
    {"outcomes", "Outcomes per arm", &LayoutOutcomes},
    {"conditional-safety", "Safety given detection", &LayoutConditionalSafety},
    {"delay", "Detection delay", &LayoutDelay},
    {"identification", "Identification errors", &LayoutIdentification},
    {"deadline", "Success versus detection delay (detection-deadline budget)", &LayoutDeadline},
    {"recoverability", "Recoverability map", &LayoutRecoverability},
    {"stratified", "Stratified tables", &LayoutStratified},
    {"world-strata", "World strata: wind and turbulence", &LayoutWorldStrata},
    {"paired", "Paired arm comparison", &LayoutPaired},
    {"convergence", "Convergence of the headline rates", &LayoutConvergence},
    {"roc", "ROC of the WSSR threshold", &LayoutRoc},
    {"zero-failure", "Zero-failure bounds", &LayoutZeroFailure},
    {"gates", "Gates", &LayoutGates},
};

}  // namespace

std::vector<std::string> SectionIds() {
  std::vector<std::string> ids;
  for (const SectionLayout& s : kSections) ids.emplace_back(s.id);
  return ids;
}

Layout LayoutReport(const json& report) {
  Layout layout;
  layout.title = "shc campaign report";
  for (const SectionLayout& s : kSections) {
    Section section{s.id, s.title, {}};
    s.layout(report, &section);
    layout.sections.push_back(std::move(section));
  }
  return layout;
}

}  // namespace shc::report
