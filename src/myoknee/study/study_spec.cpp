#include "myoknee/study/study_spec.h"

#include "myoknee/error.h"
#include "myoknee/solve/comak_tool_settings.h"

#include <fmt/format.h>

namespace myoknee::study {

void checkStudySettings(const StudySpec& spec) {
  for (const VariantSpec& v : spec.variants) {
    if (!v.comakTool) continue;
    try {
      (void)solve::mapComakToolSettings(*v.comakTool);
    } catch (const InputError& x) {
      const auto written = v.settings.find("comak_settings");
      throw InputError(inputMessage(spec.source, fmt::format("<Variant name=\"{}\">", v.name),
                                    fmt::format("comak_settings=\"{}\": {}", written != v.settings.end() ? written->second : v.comakSettings,
                                                x.what())));
    }
  }
}

}  // namespace myoknee::study
