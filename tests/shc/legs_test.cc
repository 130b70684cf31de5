// Equilibrium() of a known biased fault (issue 20, docs/oracle.md §7). With integral action on
// the positions and yaw, the closed loop's equilibrium under a constant bias input has no
// position or yaw offset: the integrators take the whole bias. So the equilibrium shift the
// oracle arm computes from (λ, ū) cannot leave a steady position error.
#include "engine/shc/legs.h"

#include <cmath>

#include <gtest/gtest.h>

#include "engine/control/controller_library.h"
#include "engine/control/helicopter_synthesis.h"

namespace shc {
namespace {

class EquilibriumTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    basis_ = new control::HelicopterDesignBasis(control::MakeHoverDesignBasis(model::HeliParameters{}));
  }
  static void TearDownTestSuite() { delete basis_; }
  static control::HelicopterDesignBasis* basis_;
};
control::HelicopterDesignBasis* EquilibriumTest::basis_ = nullptr;

TEST_F(EquilibriumTest, AKnownBiasLeavesNoSteadyPositionOrYawOffset) {
  control::ControllerLibrary library(*basis_);
  const Vector<5> trim = basis_->trim_servos;
  struct Case {
    int actuator;
    double lambda, bias;
  };
  // Grid points (the design's λ is the fault's λ): envelope flight 34's cell and a tail fault.
  for (const Case c : {Case{0, 0.55, -0.15}, Case{3, 0.60, 0.10}}) {
    SCOPED_TRACE("actuator " + std::to_string(c.actuator));
    control::DesignRequest request;
    request.actuator = c.actuator;
    request.effectiveness = c.lambda;
    request.bias = c.bias;
    const auto entry = library.Get(request);
    ASSERT_TRUE(entry->ok()) << entry->result.message;
    ASSERT_DOUBLE_EQ(entry->bucket.effectiveness, c.lambda);
    ASSERT_DOUBLE_EQ(entry->bucket.bias, c.bias);
    const ExtendedState x = Equilibrium(*entry, c.actuator, c.bias, trim);
    // A fixed point of x+ = (A + B K) x + D1 (ū − s), and not the trivial one.
    VectorXd w = VectorXd::Zero(5);
    w(c.actuator) = c.bias - trim(c.actuator);
    const VectorXd next = (entry->system.A + entry->system.B * entry->result.K) * VectorXd(x) + entry->system.D1 * w;
    EXPECT_LT((next - VectorXd(x)).norm(), 1e-9 * (1.0 + x.norm()));
    EXPECT_GT(x.segment<kExtIntegrator.size>(kExtIntegrator.start).norm(), 1e-3);
    // No steady position or yaw offset.
    EXPECT_LT(x.segment<kExtPosition.size>(kExtPosition.start).norm(), 1e-9);
    EXPECT_LT(std::abs(x(kExtYaw)), 1e-9);
  }
  // The healthy loop has no offset at all.
  const auto healthy = library.Get(control::DesignRequest{});
  ASSERT_TRUE(healthy->ok());
  EXPECT_EQ(Equilibrium(*healthy, -1, 0.0, trim).norm(), 0.0);
}

}  // namespace
}  // namespace shc
