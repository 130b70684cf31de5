#include "engine/model/parameter_path.h"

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

}  // namespace shc::model
