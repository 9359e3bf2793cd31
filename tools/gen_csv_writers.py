#!/usr/bin/env python3
"""Generates the per-type CSV writers of uvms_log2csv from the .lcm files.

  gen_csv_writers.py --out build/tools/generated/uvms/tools/csv_writers.h lcmtypes/*.lcm

Run by CMake at build time (tools/CMakeLists.txt), so a field added to a .lcm file appears in
the CSV without touching C++.

Variable-length arrays are written against a *layout*: the maximum, over all the messages of a
channel, of every size field (the `n` of `double x[n]`). uvms_log2csv reads the log twice:
pass 1 decodes every message and widens the layout (Measure), pass 2 writes the header and the
rows from it (Flatten), with an empty cell wherever a message has fewer elements than the
layout (a controller's hello with empty arrays, torque mode without joint references, ...).
A layout is an int64_t array with one *slot* per size field: first the size fields of the
struct itself (in the order the arrays use them), then, for every field whose type is a struct,
that struct's slots (one set per field, shared by all its elements: the maximum over every
element). The header this file writes holds, for every struct `pkg.name`:

  void Measure(const pkg::name& m, int64_t* dims);  // dims[slot] = max(dims[slot], size)
  void Flatten(const pkg::name* m, const std::string& prefix, const int64_t* dims, Row* row);

Flatten appends one CSV cell per scalar of the layout (comma separated, into row->line), the
column names when row->want_names is set, and an empty cell for every element the message
lacks; m == nullptr gives a row of empty cells (and, with want_names, the header alone).
A size is counted only where the array has elements: in `x[n][m]` a message with n = 0 does
not widen m. Then a table `Types()` of {type name, fingerprint T::getHash(), slot names,
measure, write, header} for every type.

Column names: a scalar field is `name`; an array `name_0`, `name_1`, ...; a 2-D array
`name_0_1` (row 0, column 1); a nested struct `outer.inner`; an array of structs `outer_2.inner`.
Cells: integers in decimal (boolean 0/1, int8_t and byte as numbers), double with "%.17g" and
float with "%.9g" (both round-trip exactly), strings always double-quoted with inner quotes
doubled (RFC 4180); an element a message does not have is an empty, unquoted cell (an empty
string is `""`).
"""
import argparse
import os
import sys

# The .lcm parser is shared with lcmtypes/gen_fits.py (which generates the Fits() check).
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "lcmtypes"))
from lcm_parse import GenError, cpp_type, parse_files  # noqa: E402

PRIMITIVES = {
    "int8_t": "Int", "int16_t": "Int", "int32_t": "Int", "int64_t": "Int", "byte": "Int",
    "boolean": "Int", "float": "Float", "double": "Double", "string": "String",
}


def compute_layouts(known):
    """Gives every struct its layout: s['own_slots'] {size field: slot}, s['nested_offsets']
    {struct-typed field: offset of that struct's slots}, s['slot_names'] (e.g. 'num_vehicles',
    'items.num_points'). Raises on a struct that contains itself."""
    done = set()

    def visit(full, stack):
        s = known[full]
        if full in done:
            return
        if full in stack:
            raise GenError(f"{s['file']}: struct {full} contains itself "
                           f"({' -> '.join(stack + [full])})")
        own, names = {}, []
        for _, _, dims in s["fields"]:
            for d in dims:
                if isinstance(d, str) and d not in own:
                    own[d] = len(names)
                    names.append(d)
        nested = {}
        for ftype, fname, _ in s["fields"]:
            if ftype in PRIMITIVES:
                continue
            sub, _ = cpp_type(s["package"], ftype)
            if sub not in known:
                raise GenError(f"field '{fname}' has type '{ftype}' ({sub}), which no .lcm "
                               "file given to the generator defines")
            visit(sub, stack + [full])
            nested[fname] = len(names)
            names.extend(f"{fname}.{n}" for n in known[sub]["slot_names"])
        s["own_slots"], s["nested_offsets"], s["slot_names"] = own, nested, names
        done.add(full)

    for full in sorted(known):
        visit(full, [])


def dim_bound(s, d):
    """Loop bound of one dimension in Flatten: the fixed size, or the layout's slot."""
    return str(d) if isinstance(d, int) else f"dims[{s['own_slots'][d]}]"


def emit_measure(out, s, full, cpp, known):
    out.append(f"inline void Measure(const {cpp}& m, int64_t* dims) {{")
    body = []
    seen = set()
    for ftype, fname, dims in s["fields"]:
        # size of dimension k: counted only if the dimensions before it are not empty
        for k, d in enumerate(dims):
            if not isinstance(d, str):
                continue
            conds = []
            for e in dims[:k]:
                if isinstance(e, int):
                    if e <= 0:
                        conds.append("false")
                else:
                    conds.append(f"m.{e} > 0")
            key = (d, tuple(conds))
            if key in seen:
                continue
            seen.add(key)
            slot = s["own_slots"][d]
            stmt = f"Widen(static_cast<int64_t>(m.{d}), &dims[{slot}]);  // {fname}{''.join(f'[{x}]' for x in dims)}"
            body.append(f"  if ({' && '.join(conds)}) {stmt}" if conds else f"  {stmt}")
        if ftype not in PRIMITIVES:
            sub, _ = cpp_type(s["package"], ftype)
            if not known[sub]["slot_names"]:
                continue  # nothing variable inside
            off = s["nested_offsets"][fname]
            body.append(f"  {{  // {ftype} {fname}" + "".join(f"[{d}]" for d in dims))
            indent = "    "
            index = ""
            for k, d in enumerate(dims):
                bound = str(d) if isinstance(d, int) else f"static_cast<int64_t>(m.{d})"
                body.append(f"{indent}for (int64_t i{k} = 0; i{k} < {bound}; ++i{k}) {{")
                indent += "  "
                index += f"[i{k}]"
            body.append(f"{indent}Measure(m.{fname}{index}, dims + {off});")
            for _ in dims:
                indent = indent[:-2]
                body.append(f"{indent}}}")
            body.append("  }")
    if not body:
        body = ["  (void)m;  // no variable-length array", "  (void)dims;"]
    out.extend(body)
    out.append("}")


def emit_field(out, s, ftype, fname, dims):
    out.append(f"  {{  // {ftype} {fname}" + "".join(f"[{d}]" for d in dims))
    indent = "    "
    index = ""
    present = "m != nullptr"  # C++ expression: this element is in the message
    parts = ["prefix", f'"{fname}']  # the column name, built as a C++ string expression
    for k, d in enumerate(dims):
        out.append(f"{indent}for (int64_t i{k} = 0; i{k} < {dim_bound(s, d)}; ++i{k}) {{")
        indent += "  "
        if isinstance(d, str):
            out.append(f"{indent}const bool p{k} = {present} && "
                       f"i{k} < static_cast<int64_t>(m->{d});")
            present = f"p{k}"
        index += f"[i{k}]"
        parts[-1] += '_"'
        parts += [f"std::to_string(i{k})", '"']

    def name_expr(suffix):
        last = parts[-1] + suffix
        return " + ".join(parts[:-1] + ([last + '"'] if last != '"' else []))

    value = f"m->{fname}{index}"
    if ftype in PRIMITIVES:
        out.append(f"{indent}if (row->want_names) row->names.push_back({name_expr('')});")
        out.append(f"{indent}if ({present}) {{")
        out.append(f"{indent}  Append{PRIMITIVES[ftype]}({value}, row);")
        out.append(f"{indent}}} else {{")
        out.append(f"{indent}  AppendEmpty(row);")
        out.append(f"{indent}}}")
    else:
        off = s["nested_offsets"][fname]
        out.append(f"{indent}Flatten({present} ? &{value} : nullptr, {name_expr('.')}, "
                   f"dims + {off}, row);")
    for _ in dims:
        indent = indent[:-2]
        out.append(f"{indent}}}")
    out.append("  }")


PREAMBLE = r"""// GENERATED by tools/gen_csv_writers.py from the .lcm files; do not edit.
// Sources: @SOURCES@
#pragma once

#include <cinttypes>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

@INCLUDES@
#include "uvms/uvms_fits.hpp"

namespace uvms::csv {

// One message flattened into one CSV line.
struct Row {
  bool want_names = false;         // fill `names` too (the header)
  std::vector<std::string> names;  // column names, in order
  std::string line;                // the cells, comma separated, no newline
  int cells = 0;                   // number of cells in `line`
  int empty_cells = 0;             // of which empty: elements the message does not have

  void Clear(bool names_too) {
    want_names = names_too;
    names.clear();
    line.clear();
    cells = 0;
    empty_cells = 0;
  }
};

inline void AppendCell(const char* text, Row* row) {
  if (row->cells++ > 0) row->line += ',';
  row->line += text;
}

// An element the message does not have (it is shorter than the channel's layout).
inline void AppendEmpty(Row* row) {
  ++row->empty_cells;
  AppendCell("", row);
}

inline void AppendInt(int64_t v, Row* row) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%" PRId64, v);
  AppendCell(buf, row);
}

inline void AppendDouble(double v, Row* row) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.17g", v);  // round-trips every double exactly
  AppendCell(buf, row);
}

inline void AppendFloat(float v, Row* row) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.9g", static_cast<double>(v));  // round-trips every float
  AppendCell(buf, row);
}

// RFC 4180: always quoted, inner quotes doubled; commas and newlines stay inside the quotes.
inline void AppendString(const std::string& v, Row* row) {
  if (row->cells++ > 0) row->line += ',';
  row->line += '"';
  for (char c : v) {
    if (c == '"') row->line += '"';
    row->line += c;
  }
  row->line += '"';
}

inline void Widen(int64_t size, int64_t* slot) {
  if (size > *slot) *slot = size;
}

// Decodes `size` bytes of event data; false if they do not decode: the counts they declare do
// not fit (uvms::fits::Fits<T>, generated by lcmtypes/gen_fits.py), or LCM's decoder refuses
// them (or throws from std::vector::resize).
template <typename T>
bool Decode(const void* data, int size, T* m) {
  if (!uvms::fits::Fits<T>(data, size)) return false;
  try {
    return m->decode(data, 0, size) >= 0;
  } catch (const std::exception&) {
    return false;
  }
}

enum class WriteResult {
  kOk,
  kDoesNotDecode,
  kExceedsLayout,  // a size above the layout from pass 1: the log changed between the passes
};

// Pass 1: decodes and widens `dims` (the channel's layout, TypeEntry::slot_names.size() slots,
// zero at the start) to the message's sizes; false if it does not decode (dims untouched).
using MeasureFn = bool (*)(const void* data, int size, int64_t* dims);
// Pass 2: decodes and flattens against the layout into `row` (cleared by the caller).
using WriteFn = WriteResult (*)(const void* data, int size, const int64_t* dims, Row* row);
// The column names of a layout, into row->names.
using HeaderFn = void (*)(const int64_t* dims, Row* row);

struct TypeEntry {
  const char* name;  // "pkg.type"
  int64_t hash;      // fingerprint, T::getHash(): the first 8 bytes of every encoded message
  std::vector<const char*> slot_names;  // the layout's size fields: "num_vehicles", "a.n", ...
  MeasureFn measure;
  WriteFn write;
  HeaderFn header;
};

"""


def generate(lcm_files):
    known = parse_files(lcm_files)
    compute_layouts(known)
    includes = "\n".join(
        f"#include \"{'/'.join(full.split('.'))}.hpp\""
        for full in sorted(known))
    sources = " ".join(sorted(os.path.basename(p) for p in lcm_files))
    out = [PREAMBLE.replace("@SOURCES@", sources).replace("@INCLUDES@", includes)]
    lines = []
    lines.append("// Declarations first: a struct may nest another one.")
    for full in sorted(known):
        _, cpp = cpp_type("", full)
        lines.append(f"inline void Measure(const {cpp}& m, int64_t* dims);")
        lines.append(f"inline void Flatten(const {cpp}* m, const std::string& prefix, "
                     "const int64_t* dims, Row* row);")
    lines.append("")
    for full in sorted(known):
        s = known[full]
        _, cpp = cpp_type("", full)
        slots = ", ".join(f"[{i}] {n}" for i, n in enumerate(s["slot_names"])) or "none"
        lines.append(f"// {full} ({os.path.basename(s['file'])}); layout slots: {slots}")
        emit_measure(lines, s, full, cpp, known)
        lines.append("")
        lines.append(f"inline void Flatten(const {cpp}* m, const std::string& prefix, "
                     "const int64_t* dims, Row* row) {")
        if not s["slot_names"]:
            lines.append("  (void)dims;  // no variable-length array")
        for ftype, fname, dims in s["fields"]:
            emit_field(lines, s, ftype, fname, dims)
        lines.append("}")
        lines.append("")
    lines.append("// Every type of the .lcm files, with its fingerprint.")
    lines.append("inline const std::vector<TypeEntry>& Types() {")
    lines.append("  static const std::vector<TypeEntry> types = {")
    for full in sorted(known):
        s = known[full]
        _, cpp = cpp_type("", full)
        n = len(s["slot_names"])
        names = ", ".join(f'"{x}"' for x in s["slot_names"])
        lines.append(f'      {{"{full}", {cpp}::getHash(), {{{names}}},')
        lines.append("       [](const void* data, int size, int64_t* dims) {")
        lines.append(f"         {cpp} m{{}};  // value-initialized: decode fills every field")
        lines.append("         if (!Decode(data, size, &m)) return false;")
        lines.append("         Measure(m, dims);")
        lines.append("         return true;")
        lines.append("       },")
        lines.append("       [](const void* data, int size, const int64_t* dims, Row* row) {")
        lines.append(f"         {cpp} m{{}};")
        lines.append("         if (!Decode(data, size, &m)) return WriteResult::kDoesNotDecode;")
        if n:
            lines.append(f"         int64_t own[{n}] = {{}};")
            lines.append("         Measure(m, own);")
            lines.append(f"         for (int i = 0; i < {n}; ++i) {{")
            lines.append("           if (own[i] > dims[i]) return WriteResult::kExceedsLayout;")
            lines.append("         }")
        lines.append('         Flatten(&m, "", dims, row);')
        lines.append("         return WriteResult::kOk;")
        lines.append("       },")
        lines.append("       [](const int64_t* dims, Row* row) {")
        lines.append("         row->want_names = true;")
        lines.append(f'         Flatten(static_cast<const {cpp}*>(nullptr), "", dims, row);')
        lines.append("       }},")
    lines.append("  };")
    lines.append("  return types;")
    lines.append("}")
    lines.append("")
    lines.append("}  // namespace uvms::csv")
    return out[0] + "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True, help="header to write")
    ap.add_argument("lcm_files", nargs="+")
    a = ap.parse_args()
    try:
        text = generate(sorted(a.lcm_files))
    except (GenError, OSError) as e:
        print(f"gen_csv_writers: error: {e}", file=sys.stderr)
        return 1
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    tmp = a.out + ".tmp"  # written whole, then renamed: never a half-written header
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(tmp, a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
