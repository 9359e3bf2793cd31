#include "csv_numbers.h"

#include <sys/stat.h>

#include <charconv>
#include <cstdint>
#include <fstream>
#include <limits>
#include <system_error>
#include <utility>

namespace uvms::tools {
namespace {

namespace fs = std::filesystem;

std::string JsonString(const std::string& s) {  // printable ASCII only (Numbers::Add)
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

// Writes `path` through a temporary file renamed into place; false on an I/O error.
bool WriteFileAtomic(const fs::path& path, const std::string& a, const std::string& b = "") {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f.write(a.data(), static_cast<std::streamsize>(a.size()));
    f.write(b.data(), static_cast<std::streamsize>(b.size()));
    f.close();
    if (f.fail()) {
      std::error_code ec;
      fs::remove(tmp, ec);
      return false;
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  return !ec;
}

}  // namespace

void Numbers::Add(const std::string& line) {
  if (!ok) return;
  const bool first = quoted.empty();
  const char* p = line.data();
  const char* end = p + line.size();
  size_t col = 0;
  while (true) {
    if (col >= columns) { ok = false; return; }
    const bool q = p < end && *p == '"';
    if (first) {
      quoted.push_back(q);
      strings.emplace_back();
    } else if (static_cast<bool>(quoted[col]) != q) {
      ok = false;
      return;
    }
    if (q) {
      std::string text;
      ++p;
      while (true) {
        if (p >= end) { ok = false; return; }
        if (*p == '"') {
          if (p + 1 < end && p[1] == '"') { text += '"'; p += 2; continue; }
          ++p;
          break;
        }
        const unsigned char c = static_cast<unsigned char>(*p);
        if (c < 0x20 || c >= 0x7f) { ok = false; return; }  // JSON and splitlines-safe only
        text += *p++;
      }
      strings[col].push_back(std::move(text));
      values.push_back(std::numeric_limits<double>::quiet_NaN());
    } else {
      const char* cell_end = p;
      while (cell_end < end && *cell_end != ',') ++cell_end;
      double v = 0.0;
      const auto r = std::from_chars(p, cell_end, v);
      if (p == cell_end || r.ec != std::errc() || r.ptr != cell_end) { ok = false; return; }
      values.push_back(v);
      p = cell_end;
    }
    ++col;
    if (p >= end) break;
    if (*p != ',') { ok = false; return; }
    ++p;
  }
  if (col != columns) ok = false;
}

bool WriteNpyCopy(const fs::path& npy_dir, const std::string& csv_path, const Numbers& n,
                  size_t rows, const std::vector<std::string>& names) {
  if (!n.ok || rows == 0) return true;
  const size_t cols = n.columns;
  if (n.values.size() != rows * cols) return true;
  struct stat st {};
  if (::stat(csv_path.c_str(), &st) != 0) return false;
  const std::string file = fs::path(csv_path).filename().string();
  // .npy version 1.0: magic, header length, a dict padded with blanks to a multiple of 64.
  std::string header = "{'descr': '<f8', 'fortran_order': True, 'shape': (" +
                       std::to_string(rows) + ", " + std::to_string(cols) + "), }";
  while ((10 + header.size() + 1) % 64 != 0) header += ' ';
  header += '\n';
  std::string head = std::string("\x93NUMPY\x01\x00", 8);
  head += static_cast<char>(header.size() & 0xff);
  head += static_cast<char>((header.size() >> 8) & 0xff);
  head += header;
  std::string body(rows * cols * sizeof(double), '\0');
  auto* out = reinterpret_cast<double*>(body.data());
  for (size_t c = 0; c < cols; ++c) {
    for (size_t r = 0; r < rows; ++r) out[c * rows + r] = n.values[r * cols + c];
  }
  if (!WriteFileAtomic(npy_dir / (file + ".npy"), head, body)) return false;
  std::string json = "{\"csv\": " + JsonString(file) + ", \"rows\": " + std::to_string(rows) +
                     ", \"csv_size\": " + std::to_string(static_cast<int64_t>(st.st_size)) +
                     ", \"csv_mtime_ns\": " +
                     std::to_string(static_cast<int64_t>(st.st_mtim.tv_sec) * 1000000000 +
                                    st.st_mtim.tv_nsec) +
                     ",\n \"columns\": [";
  for (size_t c = 0; c < cols; ++c) json += (c ? ", " : "") + JsonString(names[c]);
  json += "],\n \"strings\": {";
  bool any = false;
  for (size_t c = 0; c < cols; ++c) {
    if (!n.quoted[c]) continue;
    json += std::string(any ? ",\n  " : "\n  ") + JsonString(names[c]) + ": [";
    for (size_t r = 0; r < n.strings[c].size(); ++r) {
      json += (r ? ", " : "") + JsonString(n.strings[c][r]);
    }
    json += "]";
    any = true;
  }
  json += "}}\n";
  return WriteFileAtomic(npy_dir / (file + ".json"), json);
}

}  // namespace uvms::tools
