#pragma once
/// uvms_log2csv --npy: the numbers of a CSV once more, binary, for the Python tools
/// (uvms_summary.read_csv): DIR/<file>.npy (float64, column-major; a string column's cells
/// NaN) and DIR/<file>.json (columns, rows, the CSV's size and mtime, the strings), parsed back
/// from the very text written (std::from_chars: the same doubles as any correct reader).
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

namespace uvms::tools {

/// The cells of a channel's CSV, parsed back from the text written.
struct Numbers {
  bool ok = true;                          // false: not the plain case, no .npy
  size_t columns = 0;
  std::vector<double> values;              // row-major
  std::vector<char> quoted;                // per column: a string column
  std::vector<std::vector<std::string>> strings;  // per column (string columns only)

  /// Adds one CSV row (the line as written, no newline); any cell that is not a number or a
  /// printable-ASCII quoted string, or a column quoted in some rows only, clears `ok`.
  void Add(const std::string& line);
};

/// Writes NPY_DIR/<file>.npy and NPY_DIR/<file>.json for the closed CSV `csv_path` of `rows`
/// rows and the header `names` (each through a temporary file renamed into place). Nothing
/// for a CSV that is not the plain case (`numbers.ok` false, or not rows x columns numbers).
/// False on an I/O error.
bool WriteNpyCopy(const std::filesystem::path& npy_dir, const std::string& csv_path,
                  const Numbers& numbers, size_t rows, const std::vector<std::string>& names);

}  // namespace uvms::tools
