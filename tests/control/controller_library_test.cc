#include "engine/control/controller_library.h"

#include <atomic>
#include <cmath>
#include <map>
#include <mutex>
#include <thread>

#include <gtest/gtest.h>

#include "tests/support/shared_fixtures.h"

namespace shc::control {
namespace {

// A store that keeps the serialised text (what the SQLite `synthesis` table would hold).
class MemoryStore : public ControllerStore {
 public:
  std::optional<std::string> Load(const std::string& key) override {
    std::lock_guard lock(mutex_);
    ++loads_;
    const auto it = rows_.find(key);
    if (it == rows_.end()) return std::nullopt;
    return it->second;
  }
  void Save(const LibraryEntry& entry, const std::string& serialized) override {
    std::lock_guard lock(mutex_);
    rows_[entry.key] = serialized;
  }
  std::size_t size() const { return rows_.size(); }
  int loads() const { return loads_; }

 private:
  std::mutex mutex_;
  std::map<std::string, std::string> rows_;
  int loads_ = 0;
};

class ControllerLibraryTest : public ::testing::Test {
 protected:
  static const HelicopterDesignBasis& basis() { return test::DefaultHoverDesignBasis(); }
};

DesignRequest LeftFault(double lambda) {
  DesignRequest r;
  r.actuator = 0;
  r.effectiveness = lambda;
  return r;
}

TEST_F(ControllerLibraryTest, BucketsRoundDownAndTheKeyNamesEverything) {
  const ControllerLibrary library(basis());
  const DesignRequest b = library.Bucket(DesignRequest{0, 0.6, 0.03, 1.37});
  EXPECT_EQ(b.actuator, 0);
  EXPECT_DOUBLE_EQ(b.effectiveness, 0.6);  // a grid point stays in its own bucket
  EXPECT_DOUBLE_EQ(b.bias, 0.0);
  EXPECT_DOUBLE_EQ(b.clearance_m, 1.25);
  EXPECT_DOUBLE_EQ(library.Bucket(LeftFault(0.649)).effectiveness, 0.6);
  EXPECT_DOUBLE_EQ(library.Bucket(DesignRequest{0, 0.6, -0.01, 1.0}).bias, -0.05);
  // Healthy: actuator, λ and bias collapse to one bucket.
  const DesignRequest h = library.Bucket(DesignRequest{2, 1.0, 0.4, INFINITY});
  EXPECT_EQ(h.actuator, -1);
  EXPECT_EQ(library.Key(h), library.Key(library.Bucket(DesignRequest{})));
  const std::string key = library.Key(b);
  EXPECT_NE(key.find(basis().model_hash), std::string::npos);
  EXPECT_NE(key.find(library.setup_hash()), std::string::npos);
  EXPECT_NE(key.find("actuator=left"), std::string::npos);
  EXPECT_NE(key.find("lambda=0.6000"), std::string::npos);
  EXPECT_NE(key.find("clearance=1.2500"), std::string::npos);
  // Different weights give a different setup hash (a cached design would not apply).
  LibraryOptions other;
  other.weights.Qu *= 2.0;
  EXPECT_NE(ControllerLibrary(basis(), other).setup_hash(), library.setup_hash());
}

TEST_F(ControllerLibraryTest, SameBucketIsSolvedOnceAndInactiveObstaclesReuseTheFreeDesign) {
  MemoryStore store;
  ControllerLibrary library(basis(), LibraryOptions{}, &store);
  const auto first = library.Get(LeftFault(0.62));
  ASSERT_TRUE(first->ok()) << first->result.message;
  EXPECT_EQ(library.num_solves(), 1);
  const auto second = library.Get(LeftFault(0.64));  // same bucket [0.60, 0.65)
  EXPECT_EQ(second.get(), first.get());
  EXPECT_EQ(library.num_solves(), 1);
  // A far obstacle (clearance 10 m >> the ≈ 2 m extent of S) does not bind: no new solve.
  DesignRequest far = LeftFault(0.62);
  far.clearance_m = 10.0;
  const auto with_far = library.Get(far);
  EXPECT_EQ(with_far.get(), first.get());
  EXPECT_FALSE(with_far->obstacle_active);
  EXPECT_EQ(library.num_solves(), 1);
  EXPECT_EQ(store.size(), 1u);
  // Concurrent requests for one new bucket solve once.
  std::atomic<const LibraryEntry*> seen[2] = {nullptr, nullptr};
  std::thread a([&] { seen[0] = library.Get(LeftFault(0.8)).get(); });
  std::thread b([&] { seen[1] = library.Get(LeftFault(0.81)).get(); });
  a.join();
  b.join();
  EXPECT_EQ(seen[0].load(), seen[1].load());
  EXPECT_EQ(library.num_solves(), 2);
}

TEST_F(ControllerLibraryTest, StoredDesignsRoundTripAndAreNotSolvedAgain) {
  MemoryStore store;
  std::shared_ptr<const LibraryEntry> solved;
  {
    ControllerLibrary library(basis(), LibraryOptions{}, &store);
    solved = library.Get(DesignRequest{});
    ASSERT_TRUE(solved->ok());
  }
  // Serialisation round trip is exact (doubles are printed to round-trip).
  const std::optional<LibraryEntry> parsed = ParseEntry(SerializeEntry(*solved));
  ASSERT_TRUE(parsed.has_value());
  EXPECT_EQ(parsed->key, solved->key);
  EXPECT_EQ(parsed->result.K, solved->result.K);
  EXPECT_EQ(parsed->result.P, solved->result.P);
  EXPECT_EQ(parsed->result.Qr, solved->result.Qr);
  EXPECT_EQ(parsed->result.eta, solved->result.eta);
  EXPECT_EQ(parsed->result.certificate.block_margins, solved->result.certificate.block_margins);
  EXPECT_FALSE(ParseEntry("{not json").has_value());
  EXPECT_FALSE(ParseEntry("{\"version\": 1}").has_value());
  // A fresh library with the same store loads instead of solving.
  ControllerLibrary warm(basis(), LibraryOptions{}, &store);
  const auto loaded = warm.Get(DesignRequest{});
  EXPECT_TRUE(loaded->ok());
  EXPECT_TRUE(loaded->loaded_from_store);
  EXPECT_EQ(warm.num_solves(), 0);
  EXPECT_EQ(warm.num_loads(), 1);
  EXPECT_EQ(loaded->result.K, solved->result.K);
  EXPECT_EQ(loaded->system.A, solved->system.A);
}

// A design is a pure function of its bucket: what the process solved before (another fault, in
// another library) does not change a single bit (the campaign hash across thread counts and the
// replay of a stored flight rely on it).
TEST_F(ControllerLibraryTest, ADesignDoesNotDependOnTheSolvesBeforeIt) {
  ControllerLibrary first(basis());
  const auto alone = first.Get(LeftFault(0.6));
  ASSERT_TRUE(alone->ok());
  ControllerLibrary second(basis());
  ASSERT_TRUE(second.Get(DesignRequest{}).get()->ok());
  ASSERT_TRUE(second.Get(DesignRequest{3, 0.7, 0.0, 2.0}).get() != nullptr);
  const auto after = second.Get(LeftFault(0.6));
  ASSERT_TRUE(after->ok());
  EXPECT_EQ(after->result.K, alone->result.K);
  EXPECT_EQ(after->result.P, alone->result.P);
  EXPECT_EQ(after->result.Qr, alone->result.Qr);
  EXPECT_EQ(after->result.G, alone->result.G);
  EXPECT_EQ(after->result.Ec, alone->result.Ec);
}

TEST_F(ControllerLibraryTest, UnholdableFaultIsCachedAsInfeasible) {
  ControllerLibrary library(basis());
  const auto entry = library.Get(LeftFault(0.2));  // v_eq = 0.364 / 0.2 > 1
  EXPECT_FALSE(entry->ok());
  EXPECT_EQ(entry->result.outcome, AntiWindupOutcome::kInfeasibleSynthesis);
  EXPECT_EQ(library.num_solves(), 0);
  EXPECT_EQ(library.Get(LeftFault(0.21)).get(), entry.get());
}

// docs/oracle.md: the oracle's exact (λ, ū) lands in a (λ, ū) cell whose worst corner is not
// holdable although the fault itself is, while the effective ratio shc estimates lands in a
// holdable cell. Envelope flight 67: tail, λ = 0.2743, ū = −0.0686 (the tail trims at 0.208).
TEST_F(ControllerLibraryTest, TheTruthsCellCanBeUnholdableWhereTheTruthIsHoldable) {
  ControllerLibrary library(basis());
  constexpr int kTail = 3;
  constexpr double kLambda = 0.2743, kBias = -0.0686;
  const double s = basis().trim_servos(kTail);
  const double v_true = (s - (1.0 - kLambda) * kBias) / kLambda;  // Eq. E103 at hover
  VectorXd lambda = VectorXd::Ones(5), bias = VectorXd::Zero(5);
  lambda(kTail) = kLambda;
  bias(kTail) = kBias;
  const Headroom exact = SaturationHeadroom(basis().trim_servos, lambda, bias);
  EXPECT_TRUE(exact.holdable);
  EXPECT_NEAR(exact.equilibrium_command(kTail), v_true, 1e-12);
  EXPECT_LT(v_true, 0.95);
  // The oracle's request: both coordinates floored, headroom at the cell's worst corner
  // (λ 0.25, ū −0.10): v = (s + 0.75 · 0.10) / 0.25 > 1.
  const DesignRequest truth{kTail, kLambda, kBias};
  const DesignRequest cell = library.Bucket(truth);
  EXPECT_DOUBLE_EQ(cell.effectiveness, 0.25);
  EXPECT_DOUBLE_EQ(cell.bias, -0.1);
  const auto entry = library.Get(truth);
  EXPECT_FALSE(entry->ok());
  EXPECT_NEAR(1.0 - entry->saturation_levels(kTail), (s + 0.75 * 0.1) / 0.25, 1e-12);
  EXPECT_GT(1.0 - entry->saturation_levels(kTail), 1.1);
  EXPECT_EQ(library.num_solves(), 0);
  // The true effective ratio s / v_true (0.22) is floored to 0.20: not holdable either.
  lambda(kTail) = std::floor(s / v_true / 0.05) * 0.05;
  EXPECT_DOUBLE_EQ(lambda(kTail), 0.2);
  EXPECT_FALSE(SaturationHeadroom(basis().trim_servos, lambda, VectorXd::Zero(5), 0.05, 0.05).holdable);
  // shc's estimate in that flight, λ̂ in [0.25, 0.30) with ū = 0, is holdable: v = s / 0.25.
  lambda(kTail) = 0.25;
  const Headroom estimated = SaturationHeadroom(basis().trim_servos, lambda, VectorXd::Zero(5), 0.05, 0.05);
  EXPECT_TRUE(estimated.holdable);
  EXPECT_NEAR(estimated.equilibrium_command(kTail), s / 0.25, 1e-12);
}

}  // namespace
}  // namespace shc::control
