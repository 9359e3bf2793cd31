#!/usr/bin/env python3
"""Generates the safe pre-decode check of every bus type from the .lcm files.

  gen_fits.py --out-dir build/lcmtypes/include lcmtypes/*.lcm

writes uvms/uvms_fits.hpp (namespace uvms::fits), used by common/bus/src/validate.cc (the
processes) and by the tools (uvms_log2csv, uvms_render) alike, and uvms/uvms_fits_samples.hpp
(test messages of every type, for test/bus). Run by CMake at build time (lcmtypes/CMakeLists.txt),
so a field added to a .lcm file - before a count or anywhere else - moves every offset with it.

Why: LCM 1.3.1's generated decode resizes every array to the count it reads before it checks
the bytes are there, and its size arithmetic overflows past 2^28 elements, so a damaged or forged
count would allocate gigabytes or read out of bounds. Fits<T>(data, size) walks the encoding
without allocating and refuses a datagram whose declared counts do not fit its size.

The LCM wire layout walked, per struct (the top level after its 8-byte fingerprint; a nested
struct has none):
  - fields in declaration order, big-endian, no padding;
  - a scalar of a primitive type: its size (boolean, int8_t, byte 1; int16_t 2; int32_t, float 4;
    int64_t, double 8); a field used as an array dimension (a count) is read, and refused if
    negative;
  - a string: int32 length including the NUL, then that many bytes (length >= 1: LCM's decode
    assigns length - 1 characters);
  - an array x[d0][d1]...: the product of its dimensions (fixed sizes or earlier counts) of
    elements, row after row; primitive elements as one block, strings and nested structs one
    element after the other;
  - a nested struct: its own fields, the same way (arrays of them: each element in turn).
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from lcm_parse import (GenError, PRIMITIVE_TYPES, WIRE_BYTES, cpp_type,  # noqa: E402
                       parse_files)


def count_fields(s):
    return {d for _, _, dims in s["fields"] for d in dims if isinstance(d, str)}


def check_types(known):
    """Every nested type is defined, and no struct contains itself."""
    state = {}

    def visit(full, stack):
        if state.get(full) == "done":
            return
        if full in stack:
            raise GenError(f"{known[full]['file']}: struct {full} contains itself "
                           f"({' -> '.join(stack + [full])})")
        s = known[full]
        for ftype, fname, _ in s["fields"]:
            if ftype in PRIMITIVE_TYPES:
                continue
            sub, _ = cpp_type(s["package"], ftype)
            if sub not in known:
                raise GenError(f"{s['file']}: field '{fname}' has type '{ftype}' ({sub}), which "
                               "no .lcm file given to the generator defines")
            visit(sub, stack + [full])
        state[full] = "done"

    for full in sorted(known):
        visit(full, [])


def min_bytes(known, full, memo):
    """The smallest encoding of a struct (no fingerprint): every variable array empty, every
    string "" (4 + 1 bytes)."""
    if full in memo:
        return memo[full]
    s = known[full]
    total = 0
    for ftype, _, dims in s["fields"]:
        if any(isinstance(d, str) for d in dims):
            continue  # may be empty
        n = 1
        for d in dims:
            n *= d
        if ftype in WIRE_BYTES:
            total += n * WIRE_BYTES[ftype]
        elif ftype == "string":
            total += n * 5
        else:
            total += n * min_bytes(known, cpp_type(s["package"], ftype)[0], memo)
    memo[full] = total
    return total


def element_count(dims):
    """C++ expression of the number of elements of an array (1 for a scalar)."""
    if all(isinstance(d, int) for d in dims):
        n = 1
        for d in dims:
            n *= d
        return str(n)
    return "Count({" + ", ".join(str(d) if isinstance(d, int) else f"c_{d}" for d in dims) + "})"


def emit_walk(out, full, known, memo):
    s = known[full]
    _, cpp = cpp_type("", full)
    counts = count_fields(s)
    uses_p = any(f[1] in counts or f[0] not in WIRE_BYTES for f in s["fields"])
    out.append(f"// {full} ({os.path.basename(s['file'])})")
    out.append(f"inline bool Walk(const ::{cpp}*, const unsigned char* p, int64_t size, "
               "int64_t* at, std::vector<CountField>* counts) {")
    if not uses_p:
        out.append("  (void)p;  // no count, string or nested struct: nothing to read")
    if not counts:
        out.append("  (void)counts;  // no count field")
    for ftype, fname, dims in s["fields"]:
        shape = "".join(f"[{d}]" for d in dims)
        n = element_count(dims)
        if not dims and fname in counts:
            out.append(f"  int64_t c_{fname} = 0;  // count")
            out.append(f'  if (counts != nullptr) counts->push_back({{"{full}", "{fname}", *at, '
                       f"{WIRE_BYTES[ftype]}}});")
            out.append(f"  if (!ReadCount(p, size, at, {WIRE_BYTES[ftype]}, &c_{fname})) "
                       "return false;")
        elif ftype in WIRE_BYTES:
            out.append(f"  if (!Skip(size, at, {n}, {WIRE_BYTES[ftype]})) return false;  "
                       f"// {ftype} {fname}{shape}")
        elif ftype == "string":
            out.append(f"  if (!SkipStrings(p, size, at, {n})) return false;  // string {fname}{shape}")
        else:
            sub, sub_cpp = cpp_type(s["package"], ftype)
            out.append(f"  {{  // {ftype} {fname}{shape}")
            out.append(f"    const int64_t n = {n};")
            out.append(f"    if (!Room(size, *at, n, {min_bytes(known, sub, memo)})) return false;")
            out.append("    for (int64_t i = 0; i < n; ++i) {")
            out.append(f"      if (!Walk(static_cast<const ::{sub_cpp}*>(nullptr), p, size, at, "
                       "counts)) return false;")
            out.append("    }")
            out.append("  }")
    out.append("  return true;")
    out.append("}")
    out.append("")


FITS_PREAMBLE = r"""// GENERATED by lcmtypes/gen_fits.py from the .lcm files; do not edit.
// Sources: @SOURCES@
//
// Fits<T>(data, size): the datagram's declared array counts and string lengths fit its size, so
// LCM's generated T::decode can be called without allocating beyond it (it resizes arrays to
// the counts before it checks the bytes). Walks the wire layout without allocating.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <vector>

@INCLUDES@

namespace uvms::fits {

// A count field met during the walk (CountFields(): the tests forge each one).
struct CountField {
  const char* type;   // "pkg.type" of the struct that declares it
  const char* field;  // its name
  int64_t at;         // byte offset in the datagram
  int bytes;          // its size on the wire
};

// Elements of an array: the product of its dimensions, -1 if one is negative or the product
// exceeds 2^40 (no datagram has that many bytes).
inline int64_t Count(std::initializer_list<int64_t> dims) {
  constexpr int64_t kMax = int64_t{1} << 40;
  int64_t n = 1;
  for (const int64_t d : dims) {
    if (d < 0 || d > kMax || (d > 0 && n > kMax / d)) return -1;
    n *= d;
  }
  return n;
}

// n elements of at least `bytes` bytes each fit after `at`; false for n < 0.
inline bool Room(int64_t size, int64_t at, int64_t n, int64_t bytes) {
  return n >= 0 && at <= size && (bytes == 0 || n <= (size - at) / bytes);
}

// Skips n elements of `bytes` bytes; false if n < 0 or they are not there.
inline bool Skip(int64_t size, int64_t* at, int64_t n, int64_t bytes) {
  if (!Room(size, *at, n, bytes)) return false;
  *at += n * bytes;
  return true;
}

// Reads a big-endian signed count of `bytes` bytes at *at, advancing it; false past the end or
// when the count is negative.
inline bool ReadCount(const unsigned char* p, int64_t size, int64_t* at, int bytes, int64_t* v) {
  if (*at < 0 || *at + bytes > size) return false;
  uint64_t u = 0;
  for (int i = 0; i < bytes; ++i) u = (u << 8) | p[*at + i];
  const int shift = 64 - 8 * bytes;
  *v = static_cast<int64_t>(u << shift) >> shift;  // sign-extend
  *at += bytes;
  return *v >= 0;
}

// Skips n strings: each an int32 length >= 1 (the NUL included), then that many bytes.
inline bool SkipStrings(const unsigned char* p, int64_t size, int64_t* at, int64_t n) {
  if (!Room(size, *at, n, 5)) return false;
  for (int64_t i = 0; i < n; ++i) {
    int64_t len = 0;
    if (!ReadCount(p, size, at, 4, &len) || len < 1 || !Skip(size, at, len, 1)) return false;
  }
  return true;
}

"""

FITS_API = r"""
// Bytes the encoding of a T in data[0..size) declares (the 8-byte fingerprint included), -1
// if a count or a string length is negative or does not fit. The fingerprint is not checked
// (T::decode does). With `counts`, every count field met is appended to it.
template <typename T>
int64_t WalkedSize(const void* data, int size, std::vector<CountField>* counts = nullptr) {
  if (data == nullptr || size < 8) return -1;
  int64_t at = 8;
  if (!Walk(static_cast<const T*>(nullptr), static_cast<const unsigned char*>(data), size, &at,
            counts)) {
    return -1;
  }
  return at;
}

// Every declared count of a T in data[0..size) fits the datagram (see WalkedSize).
template <typename T>
bool Fits(const void* data, int size) {
  return WalkedSize<T>(data, size) >= 0;
}

// The count fields of an encoded T, in wire order, with their byte offsets; empty if it does
// not fit.
template <typename T>
std::vector<CountField> CountFields(const void* data, int size) {
  std::vector<CountField> counts;
  if (WalkedSize<T>(data, size, &counts) < 0) counts.clear();
  return counts;
}

"""


def generate_fits(known, sources):
    includes = "\n".join(f"#include \"{'/'.join(full.split('.'))}.hpp\"" for full in sorted(known))
    out = [FITS_PREAMBLE.replace("@SOURCES@", sources).replace("@INCLUDES@", includes)]
    out.append("// Declarations first: a struct may nest another one.")
    for full in sorted(known):
        _, cpp = cpp_type("", full)
        out.append(f"inline bool Walk(const ::{cpp}*, const unsigned char* p, int64_t size, "
                   "int64_t* at, std::vector<CountField>* counts);")
    out.append("")
    memo = {}
    for full in sorted(known):
        emit_walk(out, full, known, memo)
    out.append(FITS_API)
    out.append("// Calls f(static_cast<const T*>(nullptr), \"pkg.type\") for every type of the .lcm files.")
    out.append("template <typename F>")
    out.append("void ForEachType(F&& f) {")
    for full in sorted(known):
        _, cpp = cpp_type("", full)
        out.append(f'  f(static_cast<const ::{cpp}*>(nullptr), "{full}");')
    out.append("}")
    out.append("")
    out.append("}  // namespace uvms::fits")
    return "\n".join(out) + "\n"


# Values whose every 4-byte window read as a count is negative (high bit set), so that a forged
# count, which makes the walk misread later bytes as counts, cannot land on a valid layout.
LEAF_VALUES = {"double": "-0.1", "float": "-0.1f", "string": '"ab"', "byte": "0xff",
               "boolean": "1"}


def emit_fill(out, full, known):
    s = known[full]
    _, cpp = cpp_type("", full)
    counts = count_fields(s)
    out.append(f"inline void FillSample(::{cpp}* m, int32_t n) {{")
    uses_n = bool(counts) or any(f[0] not in PRIMITIVE_TYPES for f in s["fields"])
    if not uses_n:
        out.append("  (void)n;  // no count field")
    for ftype, fname, dims in s["fields"]:
        if not dims and fname in counts:
            out.append(f"  m->{fname} = static_cast<{ftype if ftype != 'byte' else 'uint8_t'}>(n);")
            continue
        variable = any(isinstance(d, str) for d in dims)
        indent = "  "
        ref = f"m->{fname}"
        closes = 0
        for k, d in enumerate(dims):
            if variable:
                bound = str(d) if isinstance(d, int) else f"m->{d}"
                out.append(f"{indent}{ref}.resize(static_cast<size_t>({bound}));")
            out.append(f"{indent}for (auto& e{k} : {ref}) {{")
            indent += "  "
            ref = f"e{k}"
            closes += 1
        if ftype in PRIMITIVE_TYPES:
            value = LEAF_VALUES.get(ftype, "-1")
            out.append(f"{indent}{ref} = {value};  // {fname}")
        else:
            out.append(f"{indent}FillSample(&{ref}, n);  // {fname}")
        for _ in range(closes):
            indent = indent[:-2]
            out.append(f"{indent}}}")
    out.append("}")
    out.append("")


def generate_samples(known, sources, package):
    out = ["// GENERATED by lcmtypes/gen_fits.py from the .lcm files; do not edit.",
           f"// Sources: {sources}",
           "//",
           "// FillSample(&m, n): a message of every type that encodes, for the tests: every count field",
           "// n, every array of that length, every other value with its high bits set (-1, -0.1,",
           "// 0xff; booleans 1, strings \"ab\"), so that a count misread from them is negative.",
           "#pragma once",
           "",
           "#include <cstddef>",
           "#include <cstdint>",
           "",
           f'#include "{package}/uvms_fits.hpp"',
           "",
           "namespace uvms::fits {",
           ""]
    for full in sorted(known):
        _, cpp = cpp_type("", full)
        out.append(f"inline void FillSample(::{cpp}* m, int32_t n);")
    out.append("")
    for full in sorted(known):
        emit_fill(out, full, known)
    out.append("}  // namespace uvms::fits")
    return "\n".join(out) + "\n"


def write(path, text):
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    tmp = path + ".tmp"  # written whole, then renamed: never a half-written header
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(tmp, path)


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out-dir", required=True,
                    help="include directory: writes <package>/uvms_fits.hpp and uvms_fits_samples.hpp")
    ap.add_argument("--package", default="uvms", help="subdirectory of --out-dir (default uvms)")
    ap.add_argument("lcm_files", nargs="+")
    a = ap.parse_args()
    try:
        files = sorted(a.lcm_files)
        known = parse_files(files)
        check_types(known)
        sources = " ".join(os.path.basename(p) for p in files)
        fits = generate_fits(known, sources)
        samples = generate_samples(known, sources, a.package)
    except (GenError, OSError) as e:
        print(f"gen_fits: error: {e}", file=sys.stderr)
        return 1
    write(os.path.join(a.out_dir, a.package, "uvms_fits.hpp"), fits)
    write(os.path.join(a.out_dir, a.package, "uvms_fits_samples.hpp"), samples)
    return 0


if __name__ == "__main__":
    sys.exit(main())
