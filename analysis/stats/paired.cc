#include "analysis/stats/paired.h"

#include <algorithm>
#include <cmath>

#include <boost/math/distributions/binomial.hpp>

#include "engine/common/check.h"

namespace shc::stats {

PairedTable TabulatePairs(const std::vector<bool>& first, const std::vector<bool>& second) {
  SHC_CHECK(first.size() == second.size())
      << "paired outcomes need equal sizes, got " << first.size() << " and " << second.size();
  PairedTable table;
  for (std::size_t i = 0; i < first.size(); ++i) {
    if (first[i] && second[i]) {
      ++table.both;
    } else if (first[i]) {
      ++table.only_first;
    } else if (second[i]) {
      ++table.only_second;
    } else {
      ++table.neither;
    }
  }
  return table;
}

McNemarResult McNemarExact(const PairedTable& table) {
  McNemarResult result{table.only_first, table.only_second, 1.0};
  const std::uint64_t discordant = table.only_first + table.only_second;
  if (discordant == 0) return result;
  const boost::math::binomial_distribution<double> binomial(static_cast<double>(discordant), 0.5);
  const double smaller = static_cast<double>(std::min(table.only_first, table.only_second));
  result.p_value = std::min(1.0, 2.0 * boost::math::cdf(binomial, smaller));
  return result;
}

std::optional<PairedDifference> NewcombePairedDifference(const PairedTable& table,
                                                         double confidence) {
  const std::uint64_t n = table.n();
  if (n == 0) return std::nullopt;
  const std::optional<Interval> wilson1 = WilsonInterval(table.first(), confidence);
  const std::optional<Interval> wilson2 = WilsonInterval(table.second(), confidence);
  const double p1 = *table.first().p();
  const double p2 = *table.second().p();
  const double l1 = wilson1->lower;
  const double u1 = wilson1->upper;
  const double l2 = wilson2->lower;
  const double u2 = wilson2->upper;

  // Continuity-corrected correlation φ̂ (Newcombe 1998, method 10).
  const double r1 = static_cast<double>(table.both + table.only_first);
  const double r2 = static_cast<double>(table.only_second + table.neither);
  const double c1 = static_cast<double>(table.both + table.only_second);
  const double c2 = static_cast<double>(table.only_first + table.neither);
  double phi = 0.0;
  const double margin_product = r1 * r2 * c1 * c2;
  if (margin_product > 0.0) {
    const double a = static_cast<double>(table.both) * static_cast<double>(table.neither) -
                     static_cast<double>(table.only_first) * static_cast<double>(table.only_second);
    const double half_n = static_cast<double>(n) / 2.0;
    if (a > half_n) {
      phi = (a - half_n) / std::sqrt(margin_product);
    } else if (a < 0.0) {
      phi = a / std::sqrt(margin_product);
    }
  }
  const double estimate = p1 - p2;
  const double d1 = p1 - l1;
  const double e2 = u2 - p2;
  const double d2 = p2 - l2;
  const double e1 = u1 - p1;
  // max(0, ·) guards the square roots against round-off when the terms nearly cancel (|φ̂| ≤ 1).
  const double delta = std::sqrt(std::max(0.0, d1 * d1 - 2.0 * phi * d1 * e2 + e2 * e2));
  const double epsilon = std::sqrt(std::max(0.0, d2 * d2 - 2.0 * phi * d2 * e1 + e1 * e1));
  return PairedDifference{
      estimate, Interval{std::max(-1.0, estimate - delta), std::min(1.0, estimate + epsilon)}};
}

}  // namespace shc::stats
