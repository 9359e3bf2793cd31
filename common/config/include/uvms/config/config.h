#pragma once
/// Scenario configuration: YAML files with includes, and typed access whose errors name the
/// file, the line, the key and what was expected.
///
/// A file may start with `include: [a.yaml, b.yaml]` (paths relative to the including file).
/// Included files are merged first, in order, then the including file on top: maps merge key by
/// key (deeply), anything else is replaced. Every value remembers the file and line it came from.
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace uvms::config {

/// A configuration error. what() reads
/// "FILE:LINE: key 'a.b[2].c': expected ..., got ...".
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Value;  // the parsed tree (config.cc)

/// How the loaders of a process used one key (the report of `--check --key-report FILE`, from
/// which test/faults_input derives its bad-config cases instead of a hand-written list).
struct KeyUse {
  std::string path;      ///< key path, e.g. "sim.duration_s", "vehicles[1].grasp_point_m[0]"
  bool probed = false;   ///< a loader asked Has() (or Get*(key, fallback)): absence is handled
  bool used = false;     ///< a loader looked the key up (operator[]) or read its value
  /// The strictest check a read applied: "" (not read as a value), "number", "integer", "bool",
  /// "string", "positive", "nonnegative", "range" (then lo and hi).
  std::string check;
  double lo = 0.0, hi = 0.0;
};
/// Starts recording key uses of every Node in this process (off by default; single-threaded).
void StartKeyUseLog();
/// The uses recorded so far, sorted by path.
std::vector<KeyUse> KeyUses();
/// Writes KeyUses() to `file`, one line per key: PATH TAB probed TAB used TAB check TAB lo TAB hi.
/// @throws ConfigError if the file cannot be written.
void WriteKeyUses(const std::string& file);

/// A read-only view of one value in a loaded configuration, with its key path.
class Node {
 public:
  /// Loads `path` with its includes. @throws ConfigError naming the file when it is missing,
  /// empty, unparsable (with YAML's line and column), or an include cycle.
  static Node LoadFile(const std::string& path);
  /// Parses YAML text (for tests); `origin` stands in for the file name in messages.
  static Node LoadString(const std::string& yaml, const std::string& origin = "<string>");

  bool IsMap() const;
  bool IsSequence() const;
  bool IsScalar() const;
  bool IsNull() const;

  /// True when this map has `key` (a dotted path "a.b" is allowed).
  bool Has(const std::string& key) const;
  /// The value at `key` (dotted path allowed). @throws ConfigError if missing.
  Node operator[](const std::string& key) const;
  /// Sequence element. @throws ConfigError if not a sequence or out of range.
  Node operator[](size_t i) const;
  size_t size() const;  ///< elements of a sequence or entries of a map; 0 for a scalar
  std::vector<std::string> Keys() const;  ///< keys of a map in file order

  /// Typed scalars. @throws ConfigError ("expected a number", ...) on a wrong type; a number
  /// must be finite (a NaN or an infinity in a scenario is always a mistake).
  double AsDouble() const;
  int64_t AsInt() const;
  bool AsBool() const;
  std::string AsString() const;
  /// A sequence of exactly `n` numbers (any length if n < 0).
  std::vector<double> AsDoubles(int n = -1) const;
  Eigen::Vector3d AsVector3() const;

  /// Numbers with a range check; `what` names the unit or meaning, e.g. "[s]".
  double AsPositive(const std::string& what = "") const;     ///< > 0
  double AsNonNegative(const std::string& what = "") const;  ///< >= 0
  double AsInRange(double lo, double hi, const std::string& what = "") const;

  /// Convenience: value at key, or `fallback` when the key is absent.
  double GetDouble(const std::string& key, double fallback) const;
  int64_t GetInt(const std::string& key, int64_t fallback) const;
  bool GetBool(const std::string& key, bool fallback) const;
  std::string GetString(const std::string& key, const std::string& fallback) const;

  /// Refuses keys of this map that are not in `allowed` (catches typos), listing the allowed.
  void CheckKeys(const std::vector<std::string>& allowed) const;

  /// Throws ConfigError at this value: "FILE:LINE: key 'PATH': expected EXPECTED, got VALUE".
  [[noreturn]] void Fail(const std::string& expected) const;

  std::string file() const;  ///< file this value came from
  int line() const;          ///< 1-based line in that file (0 if unknown)
  const std::string& path() const { return path_; }  ///< key path, e.g. "vehicles[1].name"
  /// The value as YAML-ish text, for messages.
  std::string Describe() const;
  /// The whole merged configuration as YAML.
  std::string Dump() const;
  /// This value (the whole merged configuration for the root) as JSON, keys in file order,
  /// indented by 2, lists of scalars on one line, ending in a newline. Scalars are typed the
  /// way the loader reads them: one that AsDouble() accepts as a finite number is a JSON number
  /// (an integer written as an integer, digit for digit, when it fits in 64 bits; else the
  /// shortest decimal that reads back as the same double, always with a '.' or an exponent), `true`/`True`/`TRUE` and
  /// `false`/`False`/`FALSE` are booleans, a null (`~`, `null`, nothing) is null, anything else
  /// (also `.inf`, `.nan`, `yes`, `on`) is a string. Quoting in the YAML does not matter
  /// (the loader ignores it too). What `uvms_plant --print-config` prints and a run directory
  /// holds as config.json (scripts/run_scenario.sh); the Python tools read it.
  std::string ToJson() const;

  /// A copy of this configuration (call it on the root) in which the key path `dst` (dots and
  /// list indices, e.g. "vehicles[1].nominal.vehicle_model") holds the value at the key path
  /// `src` when `dst` is absent and `src` present; unchanged otherwise. The value keeps its
  /// file and line (messages name where it was written). Neither path counts as used in the
  /// key-use log. Used to default a belief section (`nominal:`) to the files the truth was
  /// read from.
  Node WithDefault(const std::string& dst, const std::string& src) const;
  /// A copy of this configuration (call it on the root) without the key at `path` (same path
  /// syntax as WithDefault); unchanged when it is absent.
  Node Without(const std::string& path) const;

 private:
  Node(std::shared_ptr<const Value> v, std::string path, std::shared_ptr<const Value> root);
  std::shared_ptr<const Value> value_;
  std::string path_;
  std::shared_ptr<const Value> root_;  // keeps the tree alive
};

}  // namespace uvms::config
