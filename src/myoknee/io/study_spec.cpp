#include "myoknee/io/study_spec.h"

#include "myoknee/error.h"

namespace myoknee::io {

const char* toString(Solver s) {
  switch (s) {
    case Solver::StaticOptimization: return "static_optimization";
    case Solver::EmgAssisted: return "emg_assisted";
    case Solver::Comak: return "comak";
  }
  return "?";
}

const VariantSpec& StudySpec::variant(const std::string& name) const {
  for (const auto& v : variants)
    if (v.name == name) return v;
  throw InputError(inputMessage(source, "", "a <Variant name=\"" + name + "\">"));
}

}  // namespace myoknee::io
