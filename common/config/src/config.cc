#include "uvms/config/config.h"

#include <yaml-cpp/yaml.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace uvms::config {

struct Value {
  enum class Type { kNull, kScalar, kMap, kSequence };
  Type type = Type::kNull;
  std::string scalar;
  std::vector<std::pair<std::string, std::shared_ptr<Value>>> map;  // in file order
  std::vector<std::shared_ptr<Value>> seq;
  std::string file;
  int line = 0;

  std::shared_ptr<Value> Find(const std::string& key) const {
    for (const auto& [k, v] : map) {
      if (k == key) return v;
    }
    return nullptr;
  }
};

namespace {

namespace fs = std::filesystem;

std::string Where(const std::string& file, int line) {
  return line > 0 ? file + ":" + std::to_string(line) : file;
}

std::shared_ptr<Value> Convert(const YAML::Node& n, const std::string& file) {
  auto v = std::make_shared<Value>();
  v->file = file;
  v->line = n.Mark().line >= 0 ? n.Mark().line + 1 : 0;
  switch (n.Type()) {
    case YAML::NodeType::Scalar:
      v->type = Value::Type::kScalar;
      v->scalar = n.Scalar();
      break;
    case YAML::NodeType::Sequence:
      v->type = Value::Type::kSequence;
      for (const auto& e : n) v->seq.push_back(Convert(e, file));
      break;
    case YAML::NodeType::Map:
      v->type = Value::Type::kMap;
      for (const auto& kv : n) {
        const std::string key = kv.first.as<std::string>();
        if (v->Find(key)) {
          throw ConfigError(Where(file, kv.first.Mark().line + 1) + ": key '" + key +
                            "' appears twice in one map; keep one");
        }
        v->map.emplace_back(key, Convert(kv.second, file));
      }
      break;
    default:
      v->type = Value::Type::kNull;
  }
  return v;
}

// Deep merge: maps key by key, anything else replaced by `top`.
std::shared_ptr<Value> Merge(const std::shared_ptr<Value>& base, const std::shared_ptr<Value>& top) {
  if (!base) return top;
  if (base->type != Value::Type::kMap || top->type != Value::Type::kMap) return top;
  auto out = std::make_shared<Value>(*base);
  out->file = top->file;
  out->line = top->line;
  for (const auto& [k, v] : top->map) {
    bool found = false;
    for (auto it = out->map.begin(); it != out->map.end(); ++it) {
      if (it->first == k) {
        // `key: null` (or `key: ~`) in the including file removes what an include set.
        if (v->type == Value::Type::kNull) {
          out->map.erase(it);
        } else {
          it->second = Merge(it->second, v);
        }
        found = true;
        break;
      }
    }
    if (!found && v->type != Value::Type::kNull) out->map.emplace_back(k, v);
  }
  return out;
}

std::shared_ptr<Value> ParseText(const std::string& text, const std::string& origin) {
  YAML::Node doc;
  try {
    doc = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(Where(origin, e.mark.line + 1) + ": not valid YAML (column " +
                      std::to_string(e.mark.column + 1) + "): " + e.msg +
                      "; fix the syntax at that line");
  }
  if (!doc.IsDefined() || doc.IsNull()) {
    throw ConfigError(origin + ": the file is empty; expected a YAML map of settings");
  }
  if (!doc.IsMap()) {
    throw ConfigError(origin + ": expected a YAML map of settings at the top level");
  }
  return Convert(doc, origin);
}

std::shared_ptr<Value> LoadWithIncludes(const std::string& path, std::set<std::string>& stack);

// The files an `include:` value names, merged in order (paths relative to `path`).
std::shared_ptr<Value> LoadIncluded(const Value& inc, const std::string& path,
                                    std::set<std::string>& stack) {
  std::vector<std::shared_ptr<Value>> items;
  if (inc.type == Value::Type::kScalar) {
    items.push_back(std::make_shared<Value>(inc));
  } else if (inc.type == Value::Type::kSequence) {
    items = inc.seq;
  } else {
    throw ConfigError(Where(path, inc.line) +
                      ": key 'include': expected a file name or a list of file names");
  }
  std::shared_ptr<Value> merged;
  for (const auto& item : items) {
    if (item->type != Value::Type::kScalar) {
      throw ConfigError(Where(path, item->line) + ": key 'include': expected a file name");
    }
    const fs::path inc_path = fs::path(path).parent_path() / item->scalar;
    try {
      merged = Merge(merged, LoadWithIncludes(inc_path.string(), stack));
    } catch (const ConfigError& e) {
      throw ConfigError(std::string(e.what()) + " (included from " + Where(path, item->line) + ")");
    }
  }
  return merged;
}

// `include:` inside a nested map (e.g. `nominal: {include: [...]}` or one entry of
// `vehicles:`): the files are merged under that map, the map's own keys on top.
std::shared_ptr<Value> ResolveNestedIncludes(const std::shared_ptr<Value>& v, const std::string& path,
                                             std::set<std::string>& stack, bool top_level) {
  if (v->type == Value::Type::kSequence) {
    for (auto& e : v->seq) e = ResolveNestedIncludes(e, path, stack, false);
    return v;
  }
  if (v->type != Value::Type::kMap) return v;
  std::shared_ptr<Value> inc;
  for (auto it = v->map.begin(); it != v->map.end(); ++it) {
    if (it->first == "include" && !top_level) {
      inc = it->second;
      v->map.erase(it);
      break;
    }
  }
  for (auto& [k, child] : v->map) {
    if (!(top_level && k == "include")) child = ResolveNestedIncludes(child, path, stack, false);
  }
  if (!inc) return v;
  auto merged = LoadIncluded(*inc, path, stack);
  auto out = Merge(merged, v);
  out->file = v->file;
  out->line = v->line;
  return out;
}

std::shared_ptr<Value> LoadWithIncludes(const std::string& path, std::set<std::string>& stack) {
  std::error_code ec;
  const fs::path canonical = fs::weakly_canonical(path, ec);
  const std::string key = ec ? path : canonical.string();
  if (stack.count(key) != 0) {
    throw ConfigError(path + ": include cycle: this file includes itself (directly or not)");
  }
  if (!fs::exists(path)) {
    throw ConfigError(path + ": no such file; give the path of a scenario YAML file "
                      "(e.g. config/scenarios/paper_4uvms.yaml)");
  }
  if (fs::is_directory(path)) {
    throw ConfigError(path + ": is a directory; expected a YAML file");
  }
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot be read (permissions?)");
  std::stringstream ss;
  ss << in.rdbuf();
  auto top = ParseText(ss.str(), path);
  stack.insert(key);
  top = ResolveNestedIncludes(top, path, stack, true);

  std::shared_ptr<Value> merged;
  if (auto inc = top->Find("include")) {
    merged = LoadIncluded(*inc, path, stack);
    auto& m = top->map;
    for (auto it = m.begin(); it != m.end(); ++it) {
      if (it->first == "include") {
        m.erase(it);
        break;
      }
    }
  }
  stack.erase(key);
  return Merge(merged, top);
}

bool ParseDouble(const std::string& s, double* out) {
  if (s.empty()) return false;
  errno = 0;
  char* end = nullptr;
  const double d = std::strtod(s.c_str(), &end);
  if (errno != 0 || end == s.c_str() || *end != '\0') {
    if (s == ".inf" || s == "+.inf") { *out = INFINITY; return true; }
    if (s == "-.inf") { *out = -INFINITY; return true; }
    return false;
  }
  *out = d;
  return true;
}

void EmitYaml(const Value& v, YAML::Emitter& out) {
  switch (v.type) {
    case Value::Type::kScalar: out << v.scalar; break;
    case Value::Type::kNull: out << YAML::Null; break;
    case Value::Type::kSequence: {
      bool flow = true;
      for (const auto& e : v.seq) flow = flow && e->type == Value::Type::kScalar;
      if (flow) out << YAML::Flow;
      out << YAML::BeginSeq;
      for (const auto& e : v.seq) EmitYaml(*e, out);
      out << YAML::EndSeq;
      break;
    }
    case Value::Type::kMap:
      out << YAML::BeginMap;
      for (const auto& [k, e] : v.map) {
        out << YAML::Key << k << YAML::Value;
        EmitYaml(*e, out);
      }
      out << YAML::EndMap;
      break;
  }
}

// ---- JSON (Node::ToJson)
void JsonString(const std::string& s, std::string* out) {
  static const char* kHex = "0123456789abcdef";
  *out += '"';
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    switch (c) {
      case '"': *out += "\\\""; break;
      case '\\': *out += "\\\\"; break;
      case '\b': *out += "\\b"; break;
      case '\f': *out += "\\f"; break;
      case '\n': *out += "\\n"; break;
      case '\r': *out += "\\r"; break;
      case '\t': *out += "\\t"; break;
      default:
        if (c < 0x20) {
          *out += "\\u00";
          *out += kHex[c >> 4];
          *out += kHex[c & 0xf];
        } else {
          *out += ch;  // UTF-8 passes through
        }
    }
  }
  *out += '"';
}

// An integer as JSON writes one (no sign '+', no leading zeros) that fits in int64_t.
bool IsJsonInteger(const std::string& s) {
  size_t i = s.size() > 1 && s[0] == '-' ? 1 : 0;
  if (i >= s.size()) return false;
  if (s[i] == '0' && i + 1 != s.size()) return false;
  for (size_t k = i; k < s.size(); ++k) {
    if (s[k] < '0' || s[k] > '9') return false;
  }
  errno = 0;
  char* end = nullptr;
  (void)std::strtoll(s.c_str(), &end, 10);
  return errno == 0 && *end == '\0';
}

// The shortest %g text that reads back as `d` (whole numbers below 1e16 without exponent),
// always with a '.' or an exponent (a float).
std::string JsonDouble(double d) {
  char buf[40];
  for (int precision = 1; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, d);
    if (std::strtod(buf, nullptr) == d) break;
  }
  std::string t = buf;
  // Whole numbers that %g wrote with an exponent (1.5e+03): as 1500.0.
  if (t.find('e') != std::string::npos && std::fabs(d) >= 1.0 && std::fabs(d) < 1e16 &&
      std::floor(d) == d) {
    std::snprintf(buf, sizeof buf, "%.1f", d);
    t = buf;
  }
  if (t.find_first_of(".e") == std::string::npos) t += ".0";
  return t;
}

void JsonScalar(const std::string& s, std::string* out) {
  double d = 0.0;
  if (IsJsonInteger(s)) {
    *out += s;
  } else if (ParseDouble(s, &d) && std::isfinite(d)) {
    *out += JsonDouble(d);
  } else if (s == "true" || s == "True" || s == "TRUE") {
    *out += "true";
  } else if (s == "false" || s == "False" || s == "FALSE") {
    *out += "false";
  } else {
    JsonString(s, out);
  }
}

void EmitJson(const Value& v, int indent, std::string* out) {
  const std::string pad(static_cast<size_t>(indent + 2), ' ');
  switch (v.type) {
    case Value::Type::kScalar: JsonScalar(v.scalar, out); break;
    case Value::Type::kNull: *out += "null"; break;
    case Value::Type::kSequence: {
      if (v.seq.empty()) {
        *out += "[]";
        break;
      }
      bool flat = true;
      for (const auto& e : v.seq) flat = flat && e->type != Value::Type::kMap &&
                                         e->type != Value::Type::kSequence;
      *out += '[';
      for (size_t i = 0; i < v.seq.size(); ++i) {
        if (i > 0) *out += flat ? ", " : ",";
        if (!flat) *out += "\n" + pad;
        EmitJson(*v.seq[i], indent + 2, out);
      }
      if (!flat) *out += "\n" + std::string(static_cast<size_t>(indent), ' ');
      *out += ']';
      break;
    }
    case Value::Type::kMap: {
      if (v.map.empty()) {
        *out += "{}";
        break;
      }
      *out += '{';
      for (size_t i = 0; i < v.map.size(); ++i) {
        *out += i > 0 ? ",\n" : "\n";
        *out += pad;
        JsonString(v.map[i].first, out);
        *out += ": ";
        EmitJson(*v.map[i].second, indent + 2, out);
      }
      *out += "\n" + std::string(static_cast<size_t>(indent), ' ') + '}';
      break;
    }
  }
}

// ---- key-use log (StartKeyUseLog)
bool g_log_on = false;
std::map<std::string, KeyUse>& Log() {
  static std::map<std::string, KeyUse> log;
  return log;
}
KeyUse* LogEntry(const std::string& path) {
  if (!g_log_on) return nullptr;
  KeyUse& u = Log()[path];
  u.path = path;
  return &u;
}
int Rank(const std::string& check) {
  if (check.empty()) return 0;
  if (check == "nonnegative") return 2;
  if (check == "positive") return 3;
  if (check == "range") return 4;
  return 1;
}
void LogCheck(const std::string& path, const std::string& check, double lo = 0.0, double hi = 0.0) {
  if (KeyUse* u = LogEntry(path)) {
    u->used = true;
    if (Rank(check) > Rank(u->check)) {
      u->check = check;
      u->lo = lo;
      u->hi = hi;
    }
  }
}
std::string ChildPath(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

bool HasPath(const Value& v, const std::string& key) {
  if (v.type != Value::Type::kMap) return false;
  const auto dot = key.find('.');
  auto child = v.Find(key.substr(0, dot));
  if (!child) return false;
  return dot == std::string::npos || HasPath(*child, key.substr(dot + 1));
}

}  // namespace

void StartKeyUseLog() { g_log_on = true; }

std::vector<KeyUse> KeyUses() {
  std::vector<KeyUse> out;
  for (const auto& [path, u] : Log()) out.push_back(u);
  return out;
}

void WriteKeyUses(const std::string& file) {
  std::ofstream out(file);
  for (const auto& u : KeyUses()) {
    out << u.path << '\t' << u.probed << '\t' << u.used << '\t' << u.check << '\t' << u.lo << '\t'
        << u.hi << '\n';
  }
  if (!out) throw ConfigError(file + ": cannot write the key-use report");
}

Node::Node(std::shared_ptr<const Value> v, std::string path, std::shared_ptr<const Value> root)
    : value_(std::move(v)), path_(std::move(path)), root_(std::move(root)) {}

Node Node::LoadFile(const std::string& path) {
  std::set<std::string> stack;
  auto root = LoadWithIncludes(path, stack);
  return Node(root, "", root);
}

namespace {
// `v` with `value` at the path `segs` (from `i` on), copying the maps and lists on the way;
// nullptr when a list index on the way does not exist.
std::shared_ptr<const Value> SetAt(const std::shared_ptr<const Value>& v,
                                   const std::vector<std::string>& segs, size_t i,
                                   const std::shared_ptr<const Value>& value) {
  if (i == segs.size()) return value;
  const std::string& seg = segs[i];
  auto out = std::make_shared<Value>(v ? *v : Value{});
  if (!seg.empty() && seg.front() == '[') {
    const size_t k = std::stoul(seg.substr(1, seg.size() - 2));
    if (!v || v->type != Value::Type::kSequence || k >= v->seq.size()) return nullptr;
    auto child = SetAt(v->seq[k], segs, i + 1, value);
    if (!child) return nullptr;
    out->seq[k] = std::const_pointer_cast<Value>(child);
    return out;
  }
  if (!v || v->type != Value::Type::kMap) {
    out->type = Value::Type::kMap;
    out->map.clear();
    out->seq.clear();
    out->scalar.clear();
  }
  for (auto& [k, child] : out->map) {
    if (k == seg) {
      auto c = SetAt(child, segs, i + 1, value);
      if (!c) return nullptr;
      child = std::const_pointer_cast<Value>(c);
      return out;
    }
  }
  auto c = SetAt(nullptr, segs, i + 1, value);
  if (!c) return nullptr;
  out->map.emplace_back(seg, std::const_pointer_cast<Value>(c));
  return out;
}

std::vector<std::string> SplitPath(const std::string& path) {
  std::vector<std::string> segs;
  std::string cur;
  for (char ch : path) {
    if (ch == '.' || ch == '[') {
      if (!cur.empty()) segs.push_back(cur);
      cur = ch == '[' ? "[" : "";
    } else if (ch == ']') {
      segs.push_back(cur + "]");
      cur.clear();
    } else {
      cur += ch;
    }
  }
  if (!cur.empty()) segs.push_back(cur);
  return segs;
}

bool HasFullPath(const std::shared_ptr<const Value>& v, const std::vector<std::string>& segs, size_t i) {
  if (!v) return false;
  if (i == segs.size()) return true;
  const std::string& seg = segs[i];
  if (seg.front() == '[') {
    const size_t k = std::stoul(seg.substr(1, seg.size() - 2));
    return v->type == Value::Type::kSequence && k < v->seq.size() && HasFullPath(v->seq[k], segs, i + 1);
  }
  return v->type == Value::Type::kMap && HasFullPath(v->Find(seg), segs, i + 1);
}
}  // namespace

Node Node::WithDefault(const std::string& dst, const std::string& src) const {
  // dst and the maps above it may be absent: their absence is handled (a probe, in the log).
  for (size_t cut = 0; (cut = dst.find_first_of(".[", cut + 1)) != std::string::npos;) {
    if (KeyUse* u = LogEntry(ChildPath(path_, dst.substr(0, cut)))) u->probed = true;
  }
  if (KeyUse* u = LogEntry(ChildPath(path_, dst))) u->probed = true;
  const auto segs = SplitPath(dst);
  if (segs.empty() || HasFullPath(value_, segs, 0)) return *this;
  std::shared_ptr<const Value> from = value_;
  for (const auto& seg : SplitPath(src)) {
    if (!from) break;
    if (seg.front() == '[') {
      const size_t k = std::stoul(seg.substr(1, seg.size() - 2));
      from = from->type == Value::Type::kSequence && k < from->seq.size() ? from->seq[k] : nullptr;
    } else {
      from = from->type == Value::Type::kMap ? from->Find(seg) : nullptr;
    }
  }
  if (!from) return *this;
  auto v = SetAt(value_, segs, 0, from);
  if (!v) return *this;
  return Node(v, path_, v);
}

namespace {
// `v` without the entry at `segs` (from `i` on), copying the containers on the way.
std::shared_ptr<const Value> RemoveAt(const std::shared_ptr<const Value>& v,
                                      const std::vector<std::string>& segs, size_t i) {
  auto out = std::make_shared<Value>(*v);
  const std::string& seg = segs[i];
  if (seg.front() == '[') {
    const size_t k = std::stoul(seg.substr(1, seg.size() - 2));
    if (i + 1 < segs.size()) out->seq[k] = std::const_pointer_cast<Value>(RemoveAt(v->seq[k], segs, i + 1));
    else out->seq.erase(out->seq.begin() + static_cast<std::ptrdiff_t>(k));
    return out;
  }
  for (auto it = out->map.begin(); it != out->map.end(); ++it) {
    if (it->first != seg) continue;
    if (i + 1 < segs.size()) it->second = std::const_pointer_cast<Value>(RemoveAt(it->second, segs, i + 1));
    else out->map.erase(it);
    break;
  }
  return out;
}
}  // namespace

Node Node::Without(const std::string& path) const {
  const auto segs = SplitPath(path);
  if (segs.empty() || !HasFullPath(value_, segs, 0)) return *this;
  auto v = RemoveAt(value_, segs, 0);
  return Node(v, path_, v);
}

Node Node::LoadString(const std::string& yaml, const std::string& origin) {
  auto root = ParseText(yaml, origin);
  return Node(root, "", root);
}

bool Node::IsMap() const { return value_->type == Value::Type::kMap; }
bool Node::IsSequence() const { return value_->type == Value::Type::kSequence; }
bool Node::IsScalar() const { return value_->type == Value::Type::kScalar; }
bool Node::IsNull() const { return value_->type == Value::Type::kNull; }
std::string Node::file() const { return value_->file; }
int Node::line() const { return value_->line; }

bool Node::Has(const std::string& key) const {
  if (KeyUse* u = LogEntry(ChildPath(path_, key))) u->probed = true;
  return HasPath(*value_, key);
}

Node Node::operator[](const std::string& key) const {
  const auto dot = key.find('.');
  const std::string head = key.substr(0, dot);
  const std::string child_path = ChildPath(path_, head);
  if (KeyUse* u = LogEntry(child_path)) u->used = true;
  if (!IsMap()) Fail("a map with key '" + head + "'");
  auto child = value_->Find(head);
  if (!child) {
    throw ConfigError(Where(value_->file, value_->line) + ": key '" + child_path +
                      "' is missing; add it" +
                      (path_.empty() ? std::string(" at the top level")
                                     : " under '" + path_ + "'"));
  }
  Node n(child, child_path, root_);
  return dot == std::string::npos ? n : n[key.substr(dot + 1)];
}

Node Node::operator[](size_t i) const {
  if (KeyUse* u = LogEntry(path_ + "[" + std::to_string(i) + "]")) u->used = true;
  if (!IsSequence()) Fail("a list");
  if (i >= value_->seq.size()) {
    Fail("a list with at least " + std::to_string(i + 1) + " elements");
  }
  return Node(value_->seq[i], path_ + "[" + std::to_string(i) + "]", root_);
}

size_t Node::size() const {
  if (IsSequence()) return value_->seq.size();
  if (IsMap()) return value_->map.size();
  return 0;
}

std::vector<std::string> Node::Keys() const {
  std::vector<std::string> k;
  if (IsMap()) {
    for (const auto& [key, v] : value_->map) k.push_back(key);
  }
  return k;
}

std::string Node::Describe() const {
  switch (value_->type) {
    case Value::Type::kScalar: return "'" + value_->scalar + "'";
    case Value::Type::kNull: return "nothing (null)";
    case Value::Type::kSequence: return "a list of " + std::to_string(value_->seq.size());
    case Value::Type::kMap: return "a map";
  }
  return "?";
}

void Node::Fail(const std::string& expected) const {
  throw ConfigError(Where(value_->file, value_->line) + ": key '" + path_ + "': expected " +
                    expected + ", got " + Describe());
}

double Node::AsDouble() const {
  LogCheck(path_, "number");
  double d = 0.0;
  if (!IsScalar() || !ParseDouble(value_->scalar, &d) || std::isnan(d)) Fail("a number");
  if (!std::isfinite(d)) Fail("a finite number");
  return d;
}

int64_t Node::AsInt() const {
  LogCheck(path_, "integer");
  if (!IsScalar()) Fail("an integer");
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(value_->scalar.c_str(), &end, 10);
  if (errno != 0 || value_->scalar.empty() || *end != '\0') Fail("an integer");
  return v;
}

bool Node::AsBool() const {
  LogCheck(path_, "bool");
  if (IsScalar()) {
    const std::string& s = value_->scalar;
    if (s == "true" || s == "True" || s == "yes" || s == "on") return true;
    if (s == "false" || s == "False" || s == "no" || s == "off") return false;
  }
  Fail("true or false");
}

std::string Node::AsString() const {
  LogCheck(path_, "string");
  if (!IsScalar()) Fail("a string");
  return value_->scalar;
}

std::vector<double> Node::AsDoubles(int n) const {
  if (!IsSequence()) Fail(n >= 0 ? "a list of " + std::to_string(n) + " numbers" : "a list of numbers");
  if (n >= 0 && static_cast<int>(value_->seq.size()) != n) {
    Fail("a list of " + std::to_string(n) + " numbers");
  }
  std::vector<double> out;
  for (size_t i = 0; i < value_->seq.size(); ++i) out.push_back((*this)[i].AsDouble());
  return out;
}

Eigen::Vector3d Node::AsVector3() const {
  const auto v = AsDoubles(3);
  for (size_t i = 0; i < 3; ++i) {
    if (!std::isfinite(v[i])) (*this)[i].Fail("a finite number");
  }
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

double Node::AsPositive(const std::string& what) const {
  LogCheck(path_, "positive");
  const double d = AsDouble();
  if (!(d > 0.0) || !std::isfinite(d)) Fail("a finite number > 0" + (what.empty() ? "" : " " + what));
  return d;
}

double Node::AsNonNegative(const std::string& what) const {
  LogCheck(path_, "nonnegative");
  const double d = AsDouble();
  if (!(d >= 0.0) || !std::isfinite(d)) Fail("a finite number >= 0" + (what.empty() ? "" : " " + what));
  return d;
}

double Node::AsInRange(double lo, double hi, const std::string& what) const {
  LogCheck(path_, "range", lo, hi);
  const double d = AsDouble();
  if (!(d >= lo && d <= hi)) {
    std::ostringstream os;
    os << "a number in [" << lo << ", " << hi << "]" << (what.empty() ? "" : " " + what);
    Fail(os.str());
  }
  return d;
}

double Node::GetDouble(const std::string& key, double fallback) const {
  return Has(key) ? (*this)[key].AsDouble() : fallback;
}
int64_t Node::GetInt(const std::string& key, int64_t fallback) const {
  return Has(key) ? (*this)[key].AsInt() : fallback;
}
bool Node::GetBool(const std::string& key, bool fallback) const {
  return Has(key) ? (*this)[key].AsBool() : fallback;
}
std::string Node::GetString(const std::string& key, const std::string& fallback) const {
  return Has(key) ? (*this)[key].AsString() : fallback;
}

void Node::CheckKeys(const std::vector<std::string>& allowed) const {
  if (!IsMap()) Fail("a map");
  for (const auto& [k, v] : value_->map) {
    bool ok = false;
    for (const auto& a : allowed) ok = ok || a == k;
    if (!ok) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      const std::string full = path_.empty() ? k : path_ + "." + k;
      throw ConfigError(Where(v->file, v->line) + ": key '" + full +
                        "' is not known here; expected one of: " + list);
    }
  }
}

std::string Node::ToJson() const {
  std::string out;
  EmitJson(*value_, 0, &out);
  return out + "\n";
}

std::string Node::Dump() const {
  YAML::Emitter out;
  EmitYaml(*value_, out);
  return std::string(out.c_str()) + "\n";
}

}  // namespace uvms::config
