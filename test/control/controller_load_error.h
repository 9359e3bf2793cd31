// Test helper: the message of LoadControllerConfig's ConfigError for one vehicle of a scenario
// file, or "no throw".
#pragma once

#include <string>

#include "uvms/config/config.h"
#include "uvms/ctrl/controller_config.h"

namespace uvms::ctrl::test {

inline std::string LoadError(const std::string& path, const std::string& vehicle) {
  try {
    LoadControllerConfig(config::Node::LoadFile(path), vehicle);
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "no throw";
}

}  // namespace uvms::ctrl::test
