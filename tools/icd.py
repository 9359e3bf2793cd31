#!/usr/bin/env python3
"""Keeps docs/ICD.md and the .lcm files in agreement.

The field table of every type in docs/ICD.md sits between
    <!-- BEGIN FIELDS uvms.TYPE -->  and  <!-- END FIELDS uvms.TYPE -->
and is generated from the .lcm file: one row per field with its type, dimensions and the
field's comment (unit and frame). Constants are listed too.

  icd.py --check --icd docs/ICD.md lcmtypes/*.lcm   exit 1 (and a diff) on any disagreement
  icd.py --write --icd docs/ICD.md lcmtypes/*.lcm   regenerate the tables in place
  icd.py --self-test ...                            prove that --check detects drift
"""
import argparse
import difflib
import os
import re
import sys
import tempfile

FIELD_RE = re.compile(
    r"^\s*([A-Za-z_][A-Za-z0-9_.]*)\s+([A-Za-z_][A-Za-z0-9_]*)\s*((?:\[[^\]]+\]\s*)*);\s*(?://\s*(.*))?$")
CONST_RE = re.compile(r"^\s*const\s+([A-Za-z0-9_]+)\s+(.*);\s*(?://\s*(.*))?$")


class LcmError(Exception):
    pass


def parse_lcm(path):
    """Returns (package, struct name, fields, constants). Fields: (type, name, dims, comment)."""
    package, name, fields, consts = None, None, [], []
    in_struct = False
    with open(path, encoding="utf-8") as f:
        for lineno, raw in enumerate(f, 1):
            line = raw.rstrip("\n")
            stripped = line.strip()
            if not stripped or stripped.startswith("//"):
                continue
            m = re.match(r"^package\s+([A-Za-z0-9_.]+)\s*;", stripped)
            if m:
                package = m.group(1)
                continue
            m = re.match(r"^struct\s+([A-Za-z0-9_]+)", stripped)
            if m:
                name = m.group(1)
                continue
            if stripped == "{":
                in_struct = True
                continue
            if stripped.startswith("}"):
                in_struct = False
                continue
            if not in_struct:
                continue
            m = CONST_RE.match(line)
            if m:
                for item in m.group(2).split(","):
                    cname, value = [s.strip() for s in item.split("=")]
                    consts.append((m.group(1), cname, value))
                continue
            m = FIELD_RE.match(line)
            if not m:
                raise LcmError(f"{path}:{lineno}: cannot parse field line: {stripped}")
            ftype, fname, dims, comment = m.groups()
            if not comment:
                raise LcmError(f"{path}:{lineno}: field '{fname}' has no comment; every field "
                               "needs one with its unit and frame")
            if not re.search(r"\[[^\[\]]+\]", comment):
                raise LcmError(f"{path}:{lineno}: comment of field '{fname}' gives no unit in "
                               "brackets, e.g. '[m/s]' or '[-]'")
            dims = "".join(re.findall(r"\[[^\]]+\]", dims.replace(" ", "")))
            fields.append((ftype, fname, dims, comment.strip()))
    if package is None or name is None:
        raise LcmError(f"{path}: no package or struct declaration")
    if not fields or fields[0][:2] != ("int64_t", "utime"):
        raise LcmError(f"{path}: the first field must be 'int64_t utime' (simulation time, us)")
    return package, name, fields, consts


def table(package, name, fields, consts):
    rows = ["| field | type | dims | meaning [unit] |", "|---|---|---|---|"]
    for ftype, fname, dims, comment in fields:
        rows.append(f"| `{fname}` | `{ftype}` | {dims or '-'} | {comment.replace('|', '/')} |")
    for ctype, cname, value in consts:
        rows.append(f"| const `{cname}` | `{ctype}` | - | = {value} |")
    return rows


def generate(icd_text, lcm_files):
    """Returns the ICD text with every field table regenerated, and a list of problems."""
    problems = []
    out = icd_text
    seen = set()
    for path in lcm_files:
        package, name, fields, consts = parse_lcm(path)
        key = f"{package}.{name}"
        seen.add(key)
        begin, end = f"<!-- BEGIN FIELDS {key} -->", f"<!-- END FIELDS {key} -->"
        pat = re.compile(re.escape(begin) + r"\n.*?" + re.escape(end), re.S)
        if not pat.search(out):
            problems.append(f"docs/ICD.md has no field table for {key} (add the markers "
                            f"'{begin}' and '{end}', then run tools/icd.py --write)")
            continue
        body = "\n".join([begin] + table(package, name, fields, consts) + [end])
        out = pat.sub(lambda _m: body, out)
    for key in re.findall(r"<!-- BEGIN FIELDS ([A-Za-z0-9_.]+) -->", icd_text):
        if key not in seen:
            problems.append(f"docs/ICD.md documents {key}, which has no .lcm file")
    # Every type must be named in the channel table.
    for path in lcm_files:
        _, name, _, _ = parse_lcm(path)
        if not re.search(r"^\|[^\n]*`" + re.escape(name) + r"`[^\n]*\|", icd_text.split(
                "<!-- BEGIN FIELDS")[0], re.M):
            problems.append(f"docs/ICD.md: the channel table names no channel of type {name}")
    return out, problems


def check(icd_path, lcm_files, quiet=False):
    with open(icd_path, encoding="utf-8") as f:
        text = f.read()
    try:
        new, problems = generate(text, lcm_files)
    except LcmError as e:
        print(f"icd: error: {e}", file=sys.stderr)
        return 1
    if new != text:
        problems.append("docs/ICD.md field tables differ from the .lcm files "
                        "(run tools/icd.py --write):\n" + "".join(difflib.unified_diff(
                            text.splitlines(True), new.splitlines(True), "docs/ICD.md",
                            "generated from lcmtypes")))
    if problems:
        if not quiet:
            for p in problems:
                print(f"icd: {p}", file=sys.stderr)
        return 1
    if not quiet:
        print(f"icd: docs/ICD.md agrees with {len(lcm_files)} .lcm files")
    return 0


def self_test(icd_path, lcm_files):
    """Alters copies in several ways; --check must refuse each one."""
    with open(icd_path, encoding="utf-8") as f:
        text = f.read()
    failures = 0
    with tempfile.TemporaryDirectory() as tmp:
        def refused(icd_text, files, what):
            nonlocal failures
            p = os.path.join(tmp, "ICD.md")
            with open(p, "w", encoding="utf-8") as g:
                g.write(icd_text)
            if check(p, files, quiet=True) == 0:
                print(f"icd self-test: FAILED to detect: {what}", file=sys.stderr)
                failures += 1
            else:
                print(f"icd self-test: detected: {what}")
        if check(icd_path, lcm_files, quiet=True) != 0:
            print("icd self-test: the real ICD.md does not pass --check", file=sys.stderr)
            return 1
        refused(text.replace("| `utime` |", "| `utime_x` |", 1), lcm_files, "renamed field in ICD")
        refused(text.replace("[m/s]", "[km/h]", 1), lcm_files, "changed unit in ICD")
        first = lcm_files[0]
        with open(first, encoding="utf-8") as g:
            lcm_text = g.read()
        extra = os.path.join(tmp, os.path.basename(first))
        with open(extra, "w", encoding="utf-8") as g:
            g.write(re.sub(r"^(\s*int64_t\s+utime;.*)$", r"\1\n  double added_field;  // drift [m]",
                           lcm_text, count=1, flags=re.M))
        refused(text, [extra] + lcm_files[1:], "field added to a .lcm file")
        key = re.search(r"<!-- BEGIN FIELDS ([A-Za-z0-9_.]+) -->", text).group(1)
        cut = re.sub(r"<!-- BEGIN FIELDS " + re.escape(key) + r" -->.*?<!-- END FIELDS " +
                     re.escape(key) + r" -->", "", text, flags=re.S)
        refused(cut, lcm_files, f"table of {key} removed")
    return 1 if failures else 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    mode = ap.add_mutually_exclusive_group(required=True)
    mode.add_argument("--check", action="store_true")
    mode.add_argument("--write", action="store_true")
    mode.add_argument("--self-test", action="store_true")
    ap.add_argument("--icd", required=True)
    ap.add_argument("lcm_files", nargs="+")
    a = ap.parse_args()
    files = sorted(a.lcm_files)
    if a.check:
        return check(a.icd, files)
    if a.self_test:
        return self_test(a.icd, files)
    with open(a.icd, encoding="utf-8") as f:
        text = f.read()
    try:
        new, problems = generate(text, files)
    except LcmError as e:
        print(f"icd: error: {e}", file=sys.stderr)
        return 1
    with open(a.icd, "w", encoding="utf-8") as f:
        f.write(new)
    for p in problems:
        print(f"icd: {p}", file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
