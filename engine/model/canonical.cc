#include "engine/model/canonical.h"

#include <cstdio>

#include "engine/common/hash.h"

namespace shc::model {
namespace {

class TextWriter {
 public:
  explicit TextWriter(std::string* out, std::string prefix = "") : out_(out), prefix_(std::move(prefix)) {}
  void Field(const char* name, double* v, Range range) {
    if (range.required || *v != 0.0) Line(name, Format(*v));
  }
  void Integer(const char* name, int* v, int, int) { Line(name, std::to_string(*v)); }
  void Flag(const char* name, bool* v) { Line(name, *v ? "true" : "false"); }
  void Table(const char* name, TailTable* t, Range) {
    std::string s = "[";
    for (std::size_t i = 0; i < t->size(); ++i) s += (i ? ", " : "") + Format((*t)[i]);
    Line(name, s + "]");
  }
  template <class S>
  void Section(const char* name, S* s) {
    TextWriter sub(out_, prefix_ + name + ".");
    s->Visit(&sub);
  }

 private:
  static std::string Format(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
  }
  void Line(const char* name, const std::string& value) { *out_ += prefix_ + name + " = " + value + "\n"; }
  std::string* out_;
  std::string prefix_;
};

}  // namespace

std::string CanonicalText(const HeliParameters& params) {
  std::string out;
  TextWriter w(&out);
  HeliParameters copy = params;  // Visit takes non-const pointers
  copy.Visit(&w);
  return out;
}

std::string ModelHash(const HeliParameters& params) { return HexHash(CanonicalText(params)); }

}  // namespace shc::model
