#include "engine/shc/reconfiguration.h"

#include <algorithm>
#include <cmath>

#include "engine/shc/flight.h"

namespace shc {
namespace {

class LmiLibrary final : public Reconfiguration {
 public:
  explicit LmiLibrary(double lambda_grid) : grid_(lambda_grid) {}

  std::optional<control::DesignRequest> Request(const FaultCondition& c) const override {
    control::DesignRequest request;
    request.actuator = c.actuator;
    request.effectiveness =
        c.known ? c.effectiveness : std::floor(std::clamp(c.effectiveness, 0.0, 1.0) / grid_ + 1e-9) * grid_;
    if (c.bias) request.bias = *c.bias;
    return request;
  }

  std::string Redesign(const FlightContext& context, const Scene& scene, const control::DesignRequest& request,
                       std::vector<Leg>* legs, std::size_t from, DesignLog* log) const override {
    if (context.library == nullptr) {
      Vector<5> lambda = Vector<5>::Ones();
      lambda(request.actuator) = request.effectiveness;
      const ControllerDesign post = context.controllers(lambda);
      log->Count(post);
      if (!post.ok) return "reconfiguration infeasible: " + post.message;
      for (std::size_t j = from; j < legs->size(); ++j) (*legs)[j].design = post;
      return "";
    }
    // Same references, post-fault designs.
    for (std::size_t j = from; j < legs->size(); ++j) {
      Leg& leg = (*legs)[j];
      const LegPlan one = PlanLegs(context, SceneAt(scene, leg.centre), request, 0.0);
      if (!one.ok) continue;  // keep the nominal design for that reference
      log->Count(one.legs.front().design);
      leg.design = one.legs.front().design;
      leg.equilibrium = one.legs.front().equilibrium;
    }
    return "";
  }

 private:
  double grid_;
};

class NoReconfiguration final : public Reconfiguration {
 public:
  std::optional<control::DesignRequest> Request(const FaultCondition&) const override { return std::nullopt; }
  std::string Redesign(const FlightContext&, const Scene&, const control::DesignRequest&, std::vector<Leg>*,
                       std::size_t, DesignLog*) const override {
    return "";
  }
};

}  // namespace

std::unique_ptr<Reconfiguration> MakeLmiLibraryReconfiguration(const ComponentParams& params,
                                                               const ReconfigurationSetup& setup) {
  const auto it = params.find("lambda_grid");
  return std::make_unique<LmiLibrary>(it == params.end() ? setup.spec.lambda_grid : it->second);
}

std::unique_ptr<Reconfiguration> MakeNoReconfiguration(const ComponentParams&, const ReconfigurationSetup&) {
  return std::make_unique<NoReconfiguration>();
}

}  // namespace shc
