// libFuzzer target: the scenario loaders on arbitrary YAML text, as `uvms_plant --check` and
// `uvms_ctrl --check` run them (without the Bullet plant and the OctoMap raster): parse, the
// plant's LoadPlantConfig, then every vehicle's LoadControllerConfig and UvmsController. A
// ConfigError (or another std::exception, which the processes report as a config error with
// exit 2) is the expected outcome of a bad input; a crash, an ASan report, a hang or a leak is a
// finding. Seeds: the shipped scenarios, merged (uvms_fuzz_seeds). Run by scripts/run_fuzz.sh.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>

#include "uvms/config/config.h"
#include "uvms/ctrl/controller_config.h"
#include "uvms/ctrl/uvms_controller.h"
#include "uvms/plant/plant_config.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const auto root = uvms::config::Node::LoadString(text, "fuzz.yaml");
    try {
      (void)uvms::plant::LoadPlantConfig(root);
    } catch (const std::exception&) {
    }
    for (const auto& v : uvms::ctrl::VehicleNames(root)) {
      try {
        const uvms::ctrl::UvmsController c(uvms::ctrl::LoadControllerConfig(root, v));
      } catch (const std::exception&) {
      }
    }
  } catch (const std::exception&) {
  }
  return 0;
}
