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
  return {label, FormatCount(p), FormatProbability(p["p"]), FormatInterval(p["wilson_95"]),
          FormatInterval(p["clopper_pearson_95"])};
}

// "0.9500 [0.9351, 0.9616]"
std::string ShortProportion(const json& p) {
  if (p["p"].is_null()) return kNotMeasured;
  return FormatProbability(p["p"]) + " " + FormatInterval(p["wilson_95"]);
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
  return report["campaigns"].size() > 1 ? "campaign " + Str(campaign["name"]) + ": " : "";
}

std::string Bin(const json& edges) {
  if (!edges.is_array() || edges.size() != 2) return "?";
  return "[" + FormatValue(edges[0]) + ", " + FormatValue(edges[1]) + ")";
}

std::string DistributionWilks(const json& d) {
  if (d["wilks_95_95"].is_null()) return d["n"].get<std::uint64_t>() == 0 ? kNotMeasured : "N < 59";
  return FormatValue(d["wilks_95_95"]["value"]) + " (X(" + d["wilks_95_95"]["order"].dump() + "))";
}

std::vector<std::string> DistributionRow(const std::string& label, const json& d) {
  return {label,
          d["n"].dump(),
          FormatValue(d["min"]),
          FormatValue(d["median"]),
          FormatValue(d["p95"]),
          FormatValue(d["max"]),
          FormatValue(d["mean"]),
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

PlotSeries ConvergenceSeries(const std::string& title, const json& points) {
  PlotSeries s;
  s.title = title;
  for (const json& p : points) {
    s.x.push_back(p["n"].get<double>());
    s.y.push_back(p["p"].get<double>());
    s.lower.push_back(p["wilson_95"][0].get<double>());
    s.upper.push_back(p["wilson_95"][1].get<double>());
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
  return "[" + Printf("%.4f", interval[0].get<double>()) + ", " + Printf("%.4f", interval[1].get<double>()) + "]";
}

std::string FormatValue(const json& value) {
  if (value.is_null()) return kNotMeasured;
  if (value.is_number_integer() || value.is_number_unsigned()) return value.dump();
  return Printf("%.4g", value.get<double>());
}

std::string FormatCount(const json& proportion) {
  return proportion["k"].dump() + "/" + proportion["n"].dump();
}

Layout LayoutReport(const json& report) {
  Layout layout;
  layout.title = "shc campaign report";
  std::vector<Section> s;
  auto section = [&](const char* id, const char* title) -> Section& {
    s.push_back(Section{id, title, {}});
    return s.back();
  };
  const json& campaigns = report["campaigns"];

  // ---- summary ----
  {
    Section& x = section("summary", "Summary");
    x.blocks.push_back(Text("Database " + Str(report["database"]["path"]) + " (schema version " +
                            report["database"]["schema_version"].dump() + "), report by " +
                            Str(report["generator"]) + ". Every proportion is k of n with the "
                            "two-sided 95 % Wilson and Clopper-Pearson intervals; \"not measured\" "
                            "means n = 0. Safe = reached_goal."));
    for (const json& c : campaigns) {
      Table id{"Campaign " + Str(c["name"]), {"field", "value"}, {}};
      for (const char* key : {"name", "spec_hash", "seed_hex", "engine_version", "git_sha", "model_hash",
                              "lnn_hash", "created_at", "planned_flights", "stored_flights", "stored_rows"}) {
        id.rows.push_back({key, Str(c[key])});
      }
      x.blocks.push_back(TableBlock(id));
      Table headline{Prefix(report, c) + "Headline rates per arm (p [Wilson 95 %])",
                     {"arm", "flights", "faulty", "fault-free", "P(detect)", "P(false alarm)",
                      "P(isolation)", "P(safe)"},
                     {}};
      for (const json& a : c["arms"]) {
        headline.rows.push_back({Str(a["name"]), a["flights"].dump(), a["faulty_flights"].dump(),
                                 a["fault_free_flights"].dump(), ShortProportion(a["p_detect"]),
                                 ShortProportion(a["p_false_alarm"]), ShortProportion(a["p_isolation"]),
                                 ShortProportion(a["outcomes"]["reached_goal"])});
      }
      x.blocks.push_back(TableBlock(headline));
    }
  }

  // A per-arm table of proportions, `rows` listing (label, key path).
  auto proportion_tables = [&](Section& x, const std::string& what,
                               const std::vector<std::pair<std::string, std::vector<std::string>>>& rows) {
    for (const json& c : campaigns) {
      Table t{Prefix(report, c) + what, kProportionHeader, {}};
      t.header[0] = "arm: rate";
      for (const json& a : c["arms"]) {
        for (const auto& [label, path] : rows) {
          const json* p = &a;
          for (const std::string& key : path) p = &(*p)[key];
          t.rows.push_back(ProportionRow(Str(a["name"]) + ": " + label, *p));
        }
      }
      x.blocks.push_back(TableBlock(t));
    }
  };

  {
    Section& x = section("detection", "Detection");
    x.blocks.push_back(Text("P(detect) = detected faulty flights / faulty flights (v_detection); "
                            "P(missed) = faulty flights never detected / faulty flights."));
    proportion_tables(x, "Detection", {{"P(detect)", {"p_detect"}}, {"P(missed)", {"p_missed"}}});
  }
  {
    Section& x = section("false-alarm", "False alarms");
    x.blocks.push_back(Text("P(false alarm) per flight = fault-free flights with an alarm / fault-free "
                            "flights; per flight hour = alarms in fault-free flights / their flight "
                            "hours (Garwood exact Poisson interval). Without fault-free flights both "
                            "are not measured. The last table counts alarms before onset over all "
                            "flights (faulty flights contribute their pre-onset time)."));
    proportion_tables(x, "False alarms per fault-free flight", {{"P(false alarm)", {"p_false_alarm"}}});
    for (const json& c : campaigns) {
      for (const char* which : {"false_alarm_per_hour", "pre_onset_alarms_all_flights"}) {
        const bool all = std::string(which) != "false_alarm_per_hour";
        Table t{Prefix(report, c) + (all ? "Pre-onset alarms, all flights, per flight hour"
                                         : "False alarms per flight hour (fault-free flights)"),
                {"arm", "alarms", "exposure [h]", "rate [1/h]", "Garwood 95 %", "upper 95 %"},
                {}};
        for (const json& a : c["arms"]) {
          const json& r = all ? a[which]["rate"] : a[which];
          t.rows.push_back({Str(a["name"]), r["count"].dump(), FormatValue(r["exposure_h"]),
                            FormatValue(r["per_hour"]),
                            r["garwood_95"].is_null() ? kNotMeasured
                                                      : "[" + FormatValue(r["garwood_95"][0]) + ", " +
                                                            FormatValue(r["garwood_95"][1]) + "]",
                            FormatValue(r["upper_95"])});
        }
        x.blocks.push_back(TableBlock(t));
      }
      proportion_tables(x, "Flights with a pre-onset alarm, all flights",
                        {{"P(pre-onset alarm)", {"pre_onset_alarms_all_flights", "flights"}}});
    }
  }
  {
    Section& x = section("isolation", "Isolation");
    x.blocks.push_back(Text("Isolation accuracy = faulty flights whose isolated actuator is the "
                            "faulty one / faulty flights (v_isolation); also among detected flights, "
                            "and the share isolated to a wrong actuator."));
    proportion_tables(x, "Isolation",
                      {{"P(correct isolation)", {"p_isolation"}},
                       {"P(correct isolation | detected)", {"p_isolation_given_detected"}},
                       {"P(wrong isolation)", {"p_wrong_isolation"}}});
  }
  {
    Section& x = section("confusion", "Isolation confusion matrix");
    x.blocks.push_back(Text("Rows: true faulty actuator; columns: isolated actuator (none = nothing "
                            "isolated). Cell: flights, row share p [Wilson 95 %]."));
    for (const json& c : campaigns) {
      for (const json& a : c["arms"]) {
        const json& m = a["confusion"];
        Table t{Prefix(report, c) + "arm " + Str(a["name"]), {"true \\ isolated"}, {}};
        for (const json& name : m["isolated_actuators"]) t.header.push_back(Str(name));
        for (std::size_t r = 0; r < m["true_actuators"].size(); ++r) {
          std::vector<std::string> row{Str(m["true_actuators"][r])};
          for (std::size_t k = 0; k < m["isolated_actuators"].size(); ++k) {
            row.push_back(m["counts"][r][k].dump() + " (" + ShortProportion(m["row_proportions"][r][k]) + ")");
          }
          t.rows.push_back(row);
        }
        x.blocks.push_back(TableBlock(t));
      }
    }
  }
  {
    Section& x = section("outcomes", "Outcomes per arm");
    x.blocks.push_back(Text("Share of the arm's flights ending in each outcome (v_outcomes)."));
    for (const json& c : campaigns) {
      Table t{Prefix(report, c) + "Outcomes", kProportionHeader, {}};
      t.header[0] = "arm: outcome";
      for (const json& a : c["arms"]) {
        for (const char* name : kOutcomeNames) {
          t.rows.push_back(ProportionRow(Str(a["name"]) + ": " + name, a["outcomes"][name]));
        }
      }
      x.blocks.push_back(TableBlock(t));
    }
  }
  {
    Section& x = section("conditional-safety", "Safety given detection");
    x.blocks.push_back(Text("P(safe | detected) and P(safe | missed) over faulty flights; P(safe) of "
                            "fault-free flights for reference."));
    proportion_tables(x, "Safety given detection",
                      {{"P(safe | detected)", {"p_safe_given_detected"}},
                       {"P(safe | missed)", {"p_safe_given_missed"}},
                       {"P(safe | fault-free)", {"p_safe_fault_free"}}});
  }
  {
    Section& x = section("delay", "Detection delay");
    x.blocks.push_back(Text("t_detect - t_fault [s] of detected faulty flights (v_detection_delay). "
                            "Type-7 quantiles; the Wilks column is the smallest order statistic that "
                            "bounds the 0.95 quantile from above with 95 % confidence (needs N >= 59)."));
    for (const json& c : campaigns) {
      Table t{Prefix(report, c) + "Detection delay [s]", kDistributionHeader, {}};
      for (const json& a : c["arms"]) t.rows.push_back(DistributionRow(Str(a["name"]), a["detection_delay_s"]));
      x.blocks.push_back(TableBlock(t));
    }
  }
  {
    Section& x = section("identification", "Identification errors");
    x.blocks.push_back(Text("lambda_hat - lambda and bias_hat - bias of faulty flights where both are "
                            "known (signed and absolute)."));
    for (const json& c : campaigns) {
      Table t{Prefix(report, c) + "Identification errors", kDistributionHeader, {}};
      for (const json& a : c["arms"]) {
        const std::string arm = Str(a["name"]);
        t.rows.push_back(DistributionRow(arm + ": lambda error", a["lambda_error"]["signed"]));
        t.rows.push_back(DistributionRow(arm + ": |lambda error|", a["lambda_error"]["abs"]));
        t.rows.push_back(DistributionRow(arm + ": bias error", a["bias_error"]["signed"]));
        t.rows.push_back(DistributionRow(arm + ": |bias error|", a["bias_error"]["abs"]));
      }
      x.blocks.push_back(TableBlock(t));
    }
  }
  {
    Section& x = section("deadline", "Success versus detection delay (detection-deadline budget)");
    x.blocks.push_back(Text("P(safe) of detected faulty flights per detection-delay bin, and "
                            "cumulatively for delay below the bin's upper edge; the delay beyond "
                            "which P(safe) falls is the detection deadline the FTC can afford."));
    for (const json& c : campaigns) {
      PlotSpec plot;
      plot.id = Id("deadline-c" + c["id"].dump());
      plot.kind = PlotSpec::Kind::kErrorBars;
      plot.title = Prefix(report, c) + "P(safe) per detection-delay bin (Wilson 95 %)";
      plot.x_label = "detection delay bin [s]";
      plot.y_label = "P(safe)";
      plot.unit_y = true;
      bool have_categories = false;
      for (const json& a : c["arms"]) {
        Table t{Prefix(report, c) + "arm " + Str(a["name"]), kProportionHeader, {}};
        t.header[0] = "delay bin [s]";
        t.header.push_back("cumulative P(safe)");
        PlotSeries series;
        series.title = Str(a["name"]);
        int i = 0;
        for (const json& b : a["deadline"]["bins"]) {
          const std::string label = "[" + FormatValue(b["lower_s"]) + ", " +
                                    (b["upper_s"].is_null() ? std::string("inf") : FormatValue(b["upper_s"])) + ")";
          if (!have_categories) plot.x_categories.push_back(label);
          std::vector<std::string> row = ProportionRow(label, b["p_safe"]);
          row.push_back(ShortProportion(b["p_safe_cumulative"]));
          t.rows.push_back(row);
          if (!b["p_safe"]["p"].is_null()) {
            series.x.push_back(i);
            series.y.push_back(b["p_safe"]["p"].get<double>());
            series.lower.push_back(b["p_safe"]["wilson_95"][0].get<double>());
            series.upper.push_back(b["p_safe"]["wilson_95"][1].get<double>());
          }
          ++i;
        }
        have_categories = true;
        std::vector<std::string> missed = ProportionRow("missed", a["deadline"]["missed"]);
        missed.push_back("");
        t.rows.push_back(missed);
        if (!series.x.empty()) plot.series.push_back(series);
        x.blocks.push_back(TableBlock(t));
      }
      if (!plot.series.empty()) x.blocks.push_back(PlotBlock(plot));
    }
  }
  {
    Section& x = section("recoverability", "Recoverability map");
    x.blocks.push_back(Text("P(safe) of faulty flights per actuator over remaining effectiveness "
                            "lambda (rows) and fault time (columns); cells show k/n."));
    for (const json& c : campaigns) {
      const json& le = c["bins"]["lambda_edges"];
      const json& te = c["bins"]["fault_time_edges_s"];
      std::vector<std::string> lambda_labels, time_labels;
      for (std::size_t i = 0; i + 1 < le.size(); ++i) lambda_labels.push_back(Bin({le[i], le[i + 1]}));
      if (!lambda_labels.empty()) lambda_labels.back().back() = ']';  // the last λ bin is closed
      for (std::size_t i = 0; i + 1 < te.size(); ++i) time_labels.push_back(Bin({te[i], te[i + 1]}));
      if (time_labels.empty()) {
        x.blocks.push_back(Text(Prefix(report, c) + "no faulty flight with a fault time: no map."));
        continue;
      }
      for (const json& a : c["arms"]) {
        x.blocks.push_back(Text(Prefix(report, c) + "arm " + Str(a["name"]) + " (unbinned faulty flights: " +
                                a["recoverability"]["unbinned_faulty_flights"].dump() + ")"));
        for (const json& m : a["recoverability"]["maps"]) {
          Table t{Prefix(report, c) + "arm " + Str(a["name"]) + ", actuator " + Str(m["actuator"]) +
                      ": P(safe), k/n",
                  {"lambda \\ t_fault [s]"},
                  {}};
          for (const std::string& l : time_labels) t.header.push_back(l);
          PlotSpec plot;
          plot.id = Id("recoverability-c" + c["id"].dump() + "-" + Str(a["name"]) + "-" + Str(m["actuator"]));
          plot.kind = PlotSpec::Kind::kHeatmap;
          plot.title = Prefix(report, c) + "arm " + Str(a["name"]) + ", " + Str(m["actuator"]) + " actuator: P(safe)";
          plot.x_label = "fault time [s]";
          plot.y_label = "lambda";
          plot.x_categories = time_labels;
          plot.y_categories = lambda_labels;
          bool any = false;
          for (std::size_t l = 0; l < m["p_safe"].size(); ++l) {
            std::vector<std::string> row{lambda_labels[l]};
            std::vector<std::optional<double>> cells;
            std::vector<std::string> texts;
            for (const json& p : m["p_safe"][l]) {
              row.push_back(p["p"].is_null() ? "n = 0" : FormatCount(p) + " " + FormatProbability(p["p"]));
              cells.push_back(p["p"].is_null() ? std::nullopt : std::optional<double>(p["p"].get<double>()));
              texts.push_back(FormatCount(p));
              any = any || !p["p"].is_null();
            }
            t.rows.push_back(row);
            plot.cells.push_back(cells);
            plot.cell_text.push_back(texts);
          }
          x.blocks.push_back(TableBlock(t));
          if (any) x.blocks.push_back(PlotBlock(plot));
        }
      }
    }
  }
  {
    Section& x = section("stratified", "Stratified tables");
    x.blocks.push_back(Text("Per stratum actuator x lambda bin x fault-time bin: N, and P(detect), "
                            "P(correct isolation), P(safe) with Wilson 95 %. Strata with N = 0 are "
                            "omitted here (they are in the JSON with null rates)."));
    for (const json& c : campaigns) {
      for (const json& a : c["arms"]) {
        Table t{Prefix(report, c) + "arm " + Str(a["name"]),
                {"actuator", "lambda bin", "fault-time bin [s]", "N", "P(detect)", "P(isolation)", "P(safe)"},
                {}};
        int empty = 0;
        for (const json& st : a["stratified"]) {
          if (st["n"].get<std::uint64_t>() == 0) {
            ++empty;
            continue;
          }
          t.rows.push_back({Str(st["actuator"]), Bin(st["lambda_bin"]), Bin(st["fault_time_bin_s"]),
                            st["n"].dump(), ShortProportion(st["p_detect"]),
                            ShortProportion(st["p_isolation"]), ShortProportion(st["p_safe"])});
        }
        t.caption += " (" + std::to_string(empty) + " empty strata omitted)";
        x.blocks.push_back(TableBlock(t));
      }
    }
  }
  {
    Section& x = section("world-strata", "World strata: wind and turbulence");
    x.blocks.push_back(Text("Per bin of the flight's steady wind speed and of its turbulence intensity W20 "
                            "(0 = no turbulence; light 7.7, moderate 15.4, severe 23.2 m/s): N, P(detect) "
                            "of the faulty flights, P(false alarm) of the fault-free flights and P(safe) of "
                            "all flights, Wilson 95 %. Still-air flights are in the first bins."));
    for (const json& c : campaigns) {
      for (const json& a : c["arms"]) {
        for (const char* key : {"wind_speed_m_s", "w20_m_s"}) {
          const bool wind = std::string(key) == "wind_speed_m_s";
          Table t{Prefix(report, c) + "arm " + Str(a["name"]) + (wind ? ": steady wind speed" : ": turbulence W20"),
                  {wind ? "wind [m/s]" : "W20 [m/s]", "N", "P(detect)", "P(false alarm)", "P(safe)"},
                  {}};
          for (const json& b : a["world_strata"][key]) {
            const std::string upper = b["upper"].is_null() ? std::string("inf") : FormatValue(b["upper"]);
            t.rows.push_back({"[" + FormatValue(b["lower"]) + ", " + upper + ")", b["n"].dump(),
                              ShortProportion(b["p_detect"]), ShortProportion(b["p_false_alarm"]),
                              ShortProportion(b["p_safe"])});
          }
          x.blocks.push_back(TableBlock(t));
        }
      }
    }
  }
  {
    Section& x = section("paired", "Paired arm comparison");
    x.blocks.push_back(Text("Pairs are the same flight_index flown in two arms (common random "
                            "numbers). Exact McNemar test on the discordant pairs (two-sided p); "
                            "difference P(safe, first) - P(safe, second) with Newcombe's paired 95 % "
                            "interval."));
    for (const json& c : campaigns) {
      Table t{Prefix(report, c) + "Paired P(safe)",
              {"first", "second", "pairs", "both safe", "only first", "only second", "neither",
               "P(safe) first", "P(safe) second", "difference [Newcombe 95 %]", "McNemar exact p"},
              {}};
      for (const json& p : c["paired"]) {
        const std::string diff = p["difference"].is_null()
                                     ? kNotMeasured
                                     : Printf("%.4f", p["difference"]["estimate"].get<double>()) + " " +
                                           FormatInterval(p["difference"]["newcombe_95"]);
        t.rows.push_back({Str(p["first"]), Str(p["second"]), p["pairs"].dump(), p["both_safe"].dump(),
                          p["only_first_safe"].dump(), p["only_second_safe"].dump(), p["neither_safe"].dump(),
                          ShortProportion(p["p_safe_first"]), ShortProportion(p["p_safe_second"]), diff,
                          FormatValue(p["mcnemar_exact_p"])});
      }
      if (t.rows.empty()) {
        x.blocks.push_back(Text(Prefix(report, c) + "only one arm: nothing to pair."));
      } else {
        x.blocks.push_back(TableBlock(t));
      }
    }
  }
  {
    Section& x = section("convergence", "Convergence of the headline rates");
    x.blocks.push_back(Text("Running estimate after the first N flights in flight-index order, with "
                            "the Wilson 95 % band (log-spaced checkpoints)."));
    for (const json& c : campaigns) {
      Table t{Prefix(report, c) + "Final estimates", {"arm", "rate", "N", "p", "Wilson 95 % half-width"}, {}};
      for (const json& a : c["arms"]) {
        PlotSpec plot;
        plot.id = Id("convergence-c" + c["id"].dump() + "-" + Str(a["name"]));
        plot.kind = PlotSpec::Kind::kLines;
        plot.title = Prefix(report, c) + "arm " + Str(a["name"]) + ": running estimates (Wilson 95 % band)";
        plot.x_label = "flights N";
        plot.y_label = "rate";
        plot.log_x = true;
        plot.unit_y = true;
        for (const char* rate : {"p_detect", "p_false_alarm", "p_safe"}) {
          const json& points = a["convergence"][rate];
          if (points.empty()) {
            t.rows.push_back({Str(a["name"]), rate, "0", kNotMeasured, kNotMeasured});
            continue;
          }
          plot.series.push_back(ConvergenceSeries(rate, points));
          const json& last = points.back();
          t.rows.push_back({Str(a["name"]), rate, last["n"].dump(), FormatProbability(last["p"]),
                            Printf("%.4f", (last["wilson_95"][1].get<double>() - last["wilson_95"][0].get<double>()) / 2)});
        }
        if (!plot.series.empty()) x.blocks.push_back(PlotBlock(plot));
      }
      x.blocks.push_back(TableBlock(t));
    }
  }
  {
    Section& x = section("roc", "ROC of the WSSR threshold");
    x.blocks.push_back(Text("Negatives: per-flight WSSR maximum before onset (whole flight if "
                            "fault-free), all flights; positives: WSSR maximum after onset, faulty "
                            "flights. A threshold alarms every flight whose maximum reaches it."));
    for (const json& c : campaigns) {
      PlotSpec plot;
      plot.id = Id("roc-c" + c["id"].dump());
      plot.kind = PlotSpec::Kind::kLines;
      plot.title = Prefix(report, c) + "ROC of the WSSR threshold";
      plot.x_label = "false-positive rate";
      plot.y_label = "true-positive rate";
      plot.unit_x = true;
      plot.unit_y = true;
      Table t{Prefix(report, c) + "ROC", {"arm", "negatives", "positives", "distinct thresholds", "AUC"}, {}};
      for (const json& a : c["arms"]) {
        const json& r = a["roc"];
        t.rows.push_back({Str(a["name"]), r["negatives"].dump(), r["positives"].dump(),
                          r["points_total"].dump(), FormatValue(r["auc"])});
        if (r["auc"].is_null()) continue;
        PlotSeries curve;
        curve.title = Str(a["name"]);
        curve.x.push_back(0.0);
        curve.y.push_back(0.0);
        for (const json& p : r["points"]) {
          curve.x.push_back(p["fpr"].get<double>());
          curve.y.push_back(p["tpr"].get<double>());
        }
        plot.series.push_back(curve);
      }
      x.blocks.push_back(TableBlock(t));
      if (!plot.series.empty()) x.blocks.push_back(PlotBlock(plot));
    }
  }
  {
    Section& x = section("zero-failure", "Zero-failure bounds");
    x.blocks.push_back(Text("For every failure-like rate with no event: the one-sided 95 % upper "
                            "bound 1 - 0.05^(1/n) (Clopper-Pearson for k = 0)."));
    for (const json& c : campaigns) {
      Table t{Prefix(report, c) + "Zero-failure bounds", {"arm", "rate", "n", "upper 95 %", "statement"}, {}};
      for (const json& z : c["zero_failure"]) {
        t.rows.push_back({Str(z["arm"]), Str(z["metric"]), z["n"].dump(), Printf("%.4g", z["upper_95"].get<double>()),
                          Str(z["statement"])});
      }
      if (t.rows.empty()) {
        x.blocks.push_back(Text(Prefix(report, c) + "no failure-like rate without events."));
      } else {
        x.blocks.push_back(TableBlock(t));
      }
      const json& needed = c["zero_failure_runs_needed_95"];
      x.blocks.push_back(Text("Flights needed for 0 failures to show p <= 1e-2 / 1e-3 / 1e-4 at 95 %: " +
                              needed["1e-2"].dump() + " / " + needed["1e-3"].dump() + " / " +
                              needed["1e-4"].dump() + "."));
    }
  }
  {
    Section& x = section("gates", "Gates");
    const json& gates = report["gates"];
    if (gates.is_null()) {
      x.blocks.push_back(Text("No gates were required (shc report --require FILE)."));
    } else {
      x.blocks.push_back(Text(std::string("Gates from ") + Str(gates["file"]) + ": " +
                              (gates["passed"].get<bool>() ? "all passed." : "FAILED.")));
      Table t{"Gate results", {"gate", "where", "campaign", "arm", "value", "result", "note"}, {}};
      for (const json& g : gates["results"]) {
        t.rows.push_back({Str(g["gate"]), Str(g["location"]), Str(g["campaign"]), Str(g["arm"]),
                          FormatValue(g["value"]), g["passed"].get<bool>() ? "pass" : "FAIL", Str(g["note"])});
      }
      x.blocks.push_back(TableBlock(t));
    }
  }
  if (report.contains("survival")) LayoutSurvival(report, &s);  // survival.h: after the summary
  layout.sections = std::move(s);
  return layout;
}

}  // namespace shc::report
