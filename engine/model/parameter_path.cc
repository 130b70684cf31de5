#include "engine/model/parameter_path.h"

#include <charconv>
#include <cmath>

namespace shc::model {
namespace {

class Collector {
 public:
  Collector(std::vector<ParameterRef>* out, std::string prefix) : out_(out), prefix_(std::move(prefix)) {}
  void Field(const char* name, double* v, Range range) { out_->push_back({prefix_ + name, v, range}); }
  void Integer(const char*, int*, int, int) {}
  void Flag(const char*, bool*) {}
  void Table(const char*, TailTable*, Range) {}
  template <class S>
  void Section(const char* name, S* s) {
    Collector sub(out_, prefix_ + name + ".");
    s->Visit(&sub);
  }

 private:
  std::vector<ParameterRef>* out_;
  std::string prefix_;
};

std::string Format(double v) {
  char buffer[32];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, v);
  return std::string(buffer, r.ptr);
}

}  // namespace

std::vector<ParameterRef> ScalarParameters(HeliParameters* params) {
  std::vector<ParameterRef> out;
  Collector c(&out, "");
  params->Visit(&c);
  return out;
}

std::optional<ParameterRef> FindParameter(HeliParameters* params, std::string_view dotted_name) {
  for (ParameterRef& ref : ScalarParameters(params)) {
    if (ref.name == dotted_name) return ref;
  }
  return std::nullopt;
}

bool InRange(const Range& r, double v) {
  return std::isfinite(v) && (r.min_open ? v > r.min : v >= r.min) && v <= r.max;
}

std::string DescribeRange(const Range& r) {
  const bool upper = r.max < 1e300;
  if (r.min <= -1e300) return upper ? "<= " + Format(r.max) : "finite";
  if (!upper) return (r.min_open ? "> " : ">= ") + Format(r.min);
  return std::string(r.min_open ? "in (" : "in [") + Format(r.min) + ", " + Format(r.max) + "]";
}

}  // namespace shc::model
