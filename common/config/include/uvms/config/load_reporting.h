#pragma once
/// Loading a process's config with the errors reported the way every process reports them.
#include <iostream>
#include <optional>
#include <string>

#include "uvms/config/config.h"

namespace uvms::config {

/// Loads `path` (with its includes) and returns load(root); with `key_report` the key uses are
/// recorded and written to that file (--check --key-report). On an error prints
/// "WHO: config error: ..." (naming the file and key) to stderr and returns nullopt (exit 2).
template <class T, class Load>
std::optional<T> LoadReporting(const std::string& who, const std::string& path,
                               const std::string& key_report, Load load) {
  if (!key_report.empty()) StartKeyUseLog();
  try {
    T loaded = load(Node::LoadFile(path));
    if (!key_report.empty()) WriteKeyUses(key_report);
    return loaded;
  } catch (const ConfigError& e) {
    std::cerr << who << ": config error: " << e.what() << std::endl;
  } catch (const std::exception& e) {
    std::cerr << who << ": config error: " << path << ": " << e.what() << std::endl;
  }
  return std::nullopt;
}

}  // namespace uvms::config
