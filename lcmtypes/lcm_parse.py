"""The .lcm parser shared by the build-time generators (lcmtypes/gen_fits.py,
tools/gen_csv_writers.py): structs with their fields in wire order, constants skipped.

A struct is {package, name, fields: [(type, name, [dims])], file}; a dim is an int (fixed size)
or the name of an earlier integer field of the same struct (a count).
"""
import re

# Primitive LCM types and their size on the wire (string: int32 length incl. NUL, then bytes).
WIRE_BYTES = {"int8_t": 1, "byte": 1, "boolean": 1, "int16_t": 2, "int32_t": 4, "float": 4,
              "int64_t": 8, "double": 8}
PRIMITIVE_TYPES = set(WIRE_BYTES) | {"string"}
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


def parse_files(lcm_files):
    """Every struct of the files, by full name ("pkg.name"); raises on a duplicate."""
    known = {}
    for p in lcm_files:
        for s in parse_lcm(p):
            full = f"{s['package']}.{s['name']}" if s["package"] else s["name"]
            if full in known:
                raise GenError(f"{s['file']}: struct {full} is also defined in "
                               f"{known[full]['file']}")
            known[full] = s
    if not known:
        raise GenError("no struct in the given .lcm files")
    return known
