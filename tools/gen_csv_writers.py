#!/usr/bin/env python3
"""Generates the per-type CSV writers of uvms_log2csv from the .lcm files.

  gen_csv_writers.py --out build/tools/generated/uvms/tools/csv_writers.h lcmtypes/*.lcm

Run by CMake at build time (tools/CMakeLists.txt), so a field added to a .lcm file appears in
the CSV without touching C++. The header it writes holds, for every struct `pkg.name`:

  void Flatten(const pkg::name& m, const std::string& prefix, Row* row);

which appends one CSV cell per scalar (comma separated, into row->line), the column names when
row->want_names is set, and into row->shape the size of every variable-length dimension met on
the way (two messages of one type with equal shapes have equal columns; row->shape_fields says
which field each size belongs to). Then a table `Types()` of
{type name, fingerprint T::getHash(), decode-and-flatten function} for every type.

Column names: a scalar field is `name`; an array `name_0`, `name_1`, ...; a 2-D array
`name_0_1` (row 0, column 1); a nested struct `outer.inner`; an array of structs `outer_2.inner`.
Cells: integers in decimal (boolean 0/1, int8_t and byte as numbers), double with "%.17g" and
float with "%.9g" (both round-trip exactly), strings always double-quoted with inner quotes
doubled (RFC 4180).
"""
import argparse
import os
import re
import sys

PRIMITIVES = {
    "int8_t": "Int", "int16_t": "Int", "int32_t": "Int", "int64_t": "Int", "byte": "Int",
    "boolean": "Int", "float": "Float", "double": "Double", "string": "String",
}
INTEGER_TYPES = {"int8_t", "int16_t", "int32_t", "int64_t", "byte"}


class GenError(Exception):
    pass


def strip_comments(text):
    """Removes // and /* */ comments, keeping newlines so that line numbers stay right."""
    text = re.sub(r"/\*.*?\*/", lambda m: "\n" * m.group(0).count("\n"), text, flags=re.S)
    return re.sub(r"//[^\n]*", "", text)


def tokenize(text):
    """Tokens with their line numbers."""
    tokens = []
    for lineno, line in enumerate(text.split("\n"), 1):
        for tok in re.findall(r"[A-Za-z_][A-Za-z0-9_.]*|-?[0-9][0-9.eExX+-]*|\S", line):
            tokens.append((tok, lineno))
    return tokens


def parse_lcm(path):
    """Returns a list of structs: {package, name, fields: [(type, name, [dims])]}; a dim is an
    int or the name of an earlier integer field. Constants are skipped."""
    with open(path, encoding="utf-8") as f:
        toks = tokenize(strip_comments(f.read()))
    pos = 0
    package = ""
    structs = []

    def where():
        return f"{path}:{toks[min(pos, len(toks) - 1)][1]}" if toks else path

    def expect(value):
        nonlocal pos
        if pos >= len(toks) or toks[pos][0] != value:
            got = toks[pos][0] if pos < len(toks) else "end of file"
            raise GenError(f"{where()}: expected '{value}', got '{got}'")
        pos += 1

    def take():
        nonlocal pos
        if pos >= len(toks):
            raise GenError(f"{path}: unexpected end of file")
        pos += 1
        return toks[pos - 1][0]

    while pos < len(toks):
        tok = take()
        if tok == "package":
            package = take()
            expect(";")
        elif tok == "struct":
            name = take()
            expect("{")
            fields = []
            while pos < len(toks) and toks[pos][0] != "}":
                if toks[pos][0] == "const":
                    while take() != ";":
                        pass
                    continue
                ftype = take()
                fname = take()
                dims = []
                while toks[pos][0] == "[":
                    take()
                    d = take()
                    expect("]")
                    if re.fullmatch(r"[0-9]+", d):
                        dims.append(int(d))
                    else:
                        known = {n: t for t, n, _ in fields}
                        if known.get(d) not in INTEGER_TYPES:
                            raise GenError(f"{where()}: array '{fname}' has dimension '{d}', "
                                           "which is not an earlier integer field of "
                                           f"{name}")
                        dims.append(d)
                expect(";")
                fields.append((ftype, fname, dims))
            expect("}")
            structs.append({"package": package, "name": name, "fields": fields, "file": path})
        else:
            raise GenError(f"{where()}: unexpected '{tok}' (expected 'package' or 'struct')")
    return structs


def cpp_type(package, lcm_type):
    """C++ class of a struct type: `other_t` (same package) or `pkg.other_t`."""
    full = lcm_type if "." in lcm_type else (f"{package}.{lcm_type}" if package else lcm_type)
    return full, "::".join(full.split("."))


def emit_field(out, package, ftype, fname, dims, known_structs):
    out.append(f"  {{  // {ftype} {fname}" + "".join(f"[{d}]" for d in dims))
    for d in dims:
        if isinstance(d, str):
            out.append(f"    row->shape.push_back(static_cast<int64_t>(m.{d}));")
            out.append(f'    row->shape_fields.push_back("{fname}[{d}]");')
    indent = "    "
    index = ""
    parts = ["prefix", f'"{fname}']  # the column name, built as a C++ string expression
    for k, d in enumerate(dims):
        bound = str(d) if isinstance(d, int) else f"static_cast<int64_t>(m.{d})"
        out.append(f"{indent}for (int64_t i{k} = 0; i{k} < {bound}; ++i{k}) {{")
        indent += "  "
        index += f"[i{k}]"
        parts[-1] += '_"'
        parts += [f"std::to_string(i{k})", '"']

    def name_expr(suffix):
        last = parts[-1] + suffix
        return " + ".join(parts[:-1] + ([last + '"'] if last != '"' else []))

    value = f"m.{fname}{index}"
    if ftype in PRIMITIVES:
        out.append(f"{indent}if (row->want_names) row->names.push_back({name_expr('')});")
        out.append(f"{indent}Append{PRIMITIVES[ftype]}({value}, row);")
    else:
        full, _ = cpp_type(package, ftype)
        if full not in known_structs:
            raise GenError(f"field '{fname}' has type '{ftype}' ({full}), which no .lcm file "
                           "given to the generator defines")
        out.append(f"{indent}Flatten({value}, {name_expr('.')}, row);")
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
#include <string>
#include <vector>

@INCLUDES@

namespace uvms::csv {

// One message flattened into one CSV line.
struct Row {
  bool want_names = false;         // fill `names` too (first message of a channel)
  std::vector<std::string> names;  // column names, in order
  std::vector<int64_t> shape;      // sizes of the variable-length dimensions met, in order
  std::vector<const char*> shape_fields;  // which: "field[size_field]", for error messages
  std::string line;                // the cells, comma separated, no newline
  int cells = 0;                   // number of cells in `line`

  void Clear(bool names_too) {
    want_names = names_too;
    names.clear();
    shape.clear();
    shape_fields.clear();
    line.clear();
    cells = 0;
  }
};

inline void AppendCell(const char* text, Row* row) {
  if (row->cells++ > 0) row->line += ',';
  row->line += text;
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

// Decodes `size` bytes of event data into the type and flattens it; false if it does not decode.
using DecodeFlattenFn = bool (*)(const void* data, int size, Row* row);

struct TypeEntry {
  const char* name;  // "pkg.type"
  int64_t hash;      // fingerprint, T::getHash(): the first 8 bytes of every encoded message
  DecodeFlattenFn decode_flatten;
};

"""


def generate(lcm_files):
    structs = []
    for p in lcm_files:
        structs.extend(parse_lcm(p))
    if not structs:
        raise GenError("no struct in the given .lcm files")
    known = {}
    for s in structs:
        full = f"{s['package']}.{s['name']}" if s["package"] else s["name"]
        if full in known:
            raise GenError(f"{s['file']}: struct {full} is also defined in {known[full]['file']}")
        known[full] = s
    includes = "\n".join(
        f"#include \"{'/'.join(full.split('.'))}.hpp\""
        for full in sorted(known))
    sources = " ".join(sorted(os.path.basename(p) for p in lcm_files))
    out = [PREAMBLE.replace("@SOURCES@", sources).replace("@INCLUDES@", includes)]
    lines = []
    lines.append("// Declarations first: a struct may nest another one.")
    for full in sorted(known):
        _, cpp = cpp_type("", full)
        lines.append(f"inline void Flatten(const {cpp}& m, const std::string& prefix, Row* row);")
    lines.append("")
    for full in sorted(known):
        s = known[full]
        _, cpp = cpp_type("", full)
        lines.append(f"// {full} ({os.path.basename(s['file'])})")
        lines.append(f"inline void Flatten(const {cpp}& m, const std::string& prefix, Row* row) {{")
        for ftype, fname, dims in s["fields"]:
            emit_field(lines, s["package"], ftype, fname, dims, known)
        lines.append("}")
        lines.append("")
    lines.append("// Every type of the .lcm files, with its fingerprint.")
    lines.append("inline const std::vector<TypeEntry>& Types() {")
    lines.append("  static const std::vector<TypeEntry> types = {")
    for full in sorted(known):
        _, cpp = cpp_type("", full)
        lines.append(f'      {{"{full}", {cpp}::getHash(),')
        lines.append('       [](const void* data, int size, Row* row) {')
        lines.append(f"         {cpp} m{{}};  // value-initialized: decode fills every field")
        lines.append("         if (m.decode(data, 0, size) < 0) return false;")
        lines.append('         Flatten(m, "", row);')
        lines.append("         return true;")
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
