# SPDX-License-Identifier: MIT
"""Generate skyobs/msgs/catalog.hpp: the layout of every LCM type, as lcm-gen parses it.

    gen_catalog.py LCM_GEN OUTPUT.hpp a_t.lcm b_t.lcm ...

It runs `lcm-gen -d` (lcm-gen's own dump of the parsed types, so the layout has one source:
the .lcm files as lcm-gen reads them) and writes, for the header-only decoder of
msgs/include/skyobs/msgs/decode.hpp:
  - constexpr tables of structs, fields and array dimensions;
  - SchemaIndex<T> for every generated C++ type;
  - check_fields(const T&, std::string&): the consistency checks encode<T> runs before
    LCM's encoder, which trusts every num_* count.
Anything it does not understand in the dump is an error: better a failed build than a
decoder that disagrees with lcm-gen.
"""
import re
import subprocess
import sys

PRIMITIVES = {
    # lcm type: (schema kind, encoded size in bytes, is integer)
    "int8_t": ("kInt8", 1, True),
    "int16_t": ("kInt16", 2, True),
    "int32_t": ("kInt32", 4, True),
    "int64_t": ("kInt64", 8, True),
    "float": ("kFloat", 4, False),
    "double": ("kDouble", 8, False),
    "boolean": ("kBoolean", 1, False),
    "byte": ("kByte", 1, False),
    "string": ("kString", 5, False),  # int32 length + NUL terminator, at least
}
STRUCT_RE = re.compile(r"^struct (?:(\w+)\.)?(\w+) \[hash=0x-?[0-9a-fA-F]+\]$")
FIELD_RE = re.compile(r"^\t(\S+)\s+(\w+)((?: \[ \((?:var|const)\) \w+ \])*)$")
DIM_RE = re.compile(r" \[ \((var|const)\) (\w+) \]")
INT32_MAX = 2**31 - 1


def fail(message):
    sys.exit("gen_catalog.py: " + message)


def parse(dump):
    structs = []
    for line in dump.splitlines():
        if not line.strip():
            continue
        m = STRUCT_RE.match(line)
        if m:
            package, name = m.group(1), m.group(2)
            if package != "skyobs":
                fail(f"type {name} is in package '{package}', expected 'skyobs'")
            structs.append({"name": name, "fields": []})
            continue
        m = FIELD_RE.match(line)
        if not m or not structs:
            fail(f"cannot parse this line of `lcm-gen -d`: {line!r}")
        type_name, field_name, dims_text = m.groups()
        dims = [(kind == "var", value) for kind, value in DIM_RE.findall(dims_text)]
        structs[-1]["fields"].append({"type": type_name, "name": field_name, "dims": dims})
    return structs


def resolve(structs):
    index = {s["name"]: i for i, s in enumerate(structs)}
    for s in structs:
        names = [f["name"] for f in s["fields"]]
        for f in s["fields"]:
            t = f["type"]
            if t in PRIMITIVES:
                f["kind"], f["size"], f["integer"] = PRIMITIVES[t]
                f["struct"] = -1
            else:
                package, _, short = t.rpartition(".")
                if package != "skyobs" or short not in index:
                    fail(f"{s['name']}.{f['name']}: unknown type {t}")
                f["kind"], f["size"], f["integer"] = "kStruct", 0, False
                f["struct"] = index[short]
            resolved = []
            for variable, value in f["dims"]:
                if variable:
                    if value not in names[: names.index(f["name"])]:
                        fail(f"{s['name']}.{f['name']}: size {value} is not an earlier field")
                    ref = s["fields"][names.index(value)]
                    if ref["dims"] or ref["type"] not in PRIMITIVES or not PRIMITIVES[ref["type"]][2]:
                        fail(f"{s['name']}.{f['name']}: size {value} is not a scalar integer")
                    ref["is_count"] = True
                    resolved.append((True, names.index(value)))
                else:
                    if not value.isdigit() or int(value) > INT32_MAX:
                        fail(f"{s['name']}.{f['name']}: bad fixed size {value}")
                    resolved.append((False, int(value)))
            f["resolved_dims"] = resolved
    # Minimum encoded size of each struct (without fingerprint); rejects recursive types,
    # which the walker does not support.
    state = {}

    def min_size(i):
        if state.get(i) == "busy":
            fail(f"type {structs[i]['name']} contains itself; recursive types are not supported")
        if i in state:
            return state[i]
        state[i] = "busy"
        total = 0
        for f in structs[i]["fields"]:
            element = f["size"] if f["struct"] < 0 else min_size(f["struct"])
            count = 1
            for variable, value in f["resolved_dims"]:
                count *= 0 if variable else value
            total += element * count
        state[i] = total
        return total

    for i, s in enumerate(structs):
        s["min_size"] = min_size(i)
    for s in structs:
        for f in s["fields"]:
            if f["struct"] >= 0 and f["dims"] and structs[f["struct"]]["min_size"] == 0:
                fail(f"{s['name']}.{f['name']}: array of {f['type']}, whose encoding may be empty")


def cpp_string(text):
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def element_check(f, expr, path_expr):
    """C++ statements checking one element (scalar or array element) of field f."""
    if f["kind"] == "kBoolean":
        return [
            f"if ({expr} != 0 && {expr} != 1) {{",
            f'  return fail(error, {path_expr}, "boolean is " + std::to_string(static_cast<int>({expr})) + ", not 0 or 1");',
            "}",
        ]
    if f["kind"] == "kString":
        return [
            f"if (const std::string why = string_problem({expr}); !why.empty()) {{",
            f"  return fail(error, {path_expr}, why);",
            "}",
        ]
    if f["kind"] == "kStruct":
        return [
            f"if (!check_fields({expr}, error)) {{",
            f"  return nest(error, {path_expr});",
            "}",
        ]
    return []


def field_check(s, f):
    """C++ statements checking field f of struct s (message `m`)."""
    name = f["name"]
    dims = f["resolved_dims"]
    needs_elements = f["kind"] in ("kBoolean", "kString", "kStruct")
    if not dims:
        return element_check(f, f"m.{name}", cpp_string(name))
    variable = any(v for v, _ in dims)
    if not variable and not needs_elements:
        return []  # C array of primitives: nothing can disagree
    lines = ["{"]
    indent = "  "
    expr = f"m.{name}"
    path = cpp_string(name)
    for level, (is_var, value) in enumerate(dims):
        i = f"i{level}"
        if is_var:
            count_name = s["fields"][value]["name"]
            n = f"n{level}"
            lines += [
                f"{indent}const std::int64_t {n} = static_cast<std::int64_t>(m.{count_name});",
                f"{indent}if ({n} < 0 || {n} > 2147483647) {{",
                f'{indent}  return fail(error, {cpp_string(count_name)}, "is " + std::to_string({n}) + ", not a count in [0, 2^31)");',
                f"{indent}}}",
                f"{indent}if (static_cast<std::int64_t>({expr}.size()) != {n}) {{",
                f'{indent}  return fail(error, {path}, "has " + std::to_string({expr}.size()) + " elements but {count_name} is " + std::to_string({n}));',
                f"{indent}}}",
            ]
            bound = f"{expr}.size()"
        else:
            if variable:  # nested std::vector even for a fixed dimension
                lines += [
                    f"{indent}if ({expr}.size() != {value}u) {{",
                    f'{indent}  return fail(error, {path}, "has " + std::to_string({expr}.size()) + " elements, expected {value}");',
                    f"{indent}}}",
                ]
            bound = f"{value}u"
        last = level == len(dims) - 1
        if last and not needs_elements:
            break
        lines.append(f"{indent}for (std::size_t {i} = 0; {i} < {bound}; ++{i}) {{")
        indent += "  "
        expr = f"{expr}[{i}]"
        path = f'{path} + std::string("[") + std::to_string({i}) + "]"'
        if last:
            lines += [indent + line for line in element_check(f, expr, path)]
    while len(indent) > 2:
        indent = indent[:-2]
        lines.append(f"{indent}}}")
    lines.append("}")
    return lines


def generate(structs, sources):
    out = []
    w = out.append
    w("// SPDX-License-Identifier: MIT")
    w("// Generated by msgs/gen_catalog.py from `lcm-gen -d` on:")
    for src in sources:
        w(f"//   {src}")
    w("// Do not edit; edit the .lcm files.")
    w("#pragma once")
    w("")
    w("#include <cstddef>")
    w("#include <cstdint>")
    w("#include <string>")
    w("")
    w('#include "skyobs/msgs/schema.hpp"')
    w("")
    for s in structs:
        w(f"#include <skyobs/{s['name']}.hpp>")
    w("")
    w("namespace skyobs::msgs::catalog {")
    w("")
    dims, fields = [], []
    for s in structs:
        s["first_field"] = len(fields)
        for f in s["fields"]:
            first_dim = len(dims)
            for is_var, value in f["resolved_dims"]:
                dims.append(f"    {{{'true' if is_var else 'false'}, {value}}},")
            fields.append(
                f"    {{{cpp_string(f['name'])}, {cpp_string(f['type'])}, Kind::{f['kind']}, "
                f"{f['size']}, {f['struct']}, {first_dim}, {len(f['resolved_dims'])}, "
                f"{'true' if f.get('is_count') else 'false'}}},  // {s['name']}")
    w("/// Array dimensions of all fields; a field's dims are kDims[first_dim, first_dim + num_dims).")
    w("inline constexpr Dim kDims[] = {")
    out.extend(dims or ["    {false, 0},  // unused: a C++ array cannot be empty"])
    w("};")
    w("")
    w("/// Fields of all structs, in encoding order; a struct's are kFields[first_field, + num_fields).")
    w("inline constexpr FieldSchema kFields[] = {")
    out.extend(fields)
    w("};")
    w("")
    w("/// Every type of the catalog, in the order of the .lcm files.")
    w("inline constexpr StructSchema kStructs[] = {")
    for s in structs:
        w(f"    {{{cpp_string(s['name'])}, {s['first_field']}, {len(s['fields'])}, {s['min_size']}}},")
    w("};")
    w("")
    w(f"inline constexpr std::int32_t kNumStructs = {len(structs)};")
    w(f"inline constexpr std::int32_t kMaxFields = {max(len(s['fields']) for s in structs)};")
    w("")
    w("}  // namespace skyobs::msgs::catalog")
    w("")
    w("namespace skyobs::msgs {")
    w("")
    for si, s in enumerate(structs):
        w(f"template <> struct SchemaIndex<::skyobs::{s['name']}> {{ static constexpr std::int32_t value = {si}; }};")
    w("")
    w("namespace detail {")
    w("")
    for s in structs:
        w(f"inline bool check_fields(const ::skyobs::{s['name']}& m, std::string& error);")
    w("")
    for s in structs:
        body = []
        for f in s["fields"]:
            body += field_check(s, f)
        w(f"inline bool check_fields(const ::skyobs::{s['name']}& m, std::string& error) {{")
        if not body:
            w("  (void)m;")
            w("  (void)error;")
        out.extend("  " + line for line in body)
        w("  return true;")
        w("}")
        w("")
    w("}  // namespace detail")
    w("}  // namespace skyobs::msgs")
    return "\n".join(out) + "\n"


def main():
    if len(sys.argv) < 4:
        fail("usage: gen_catalog.py LCM_GEN OUTPUT.hpp FILE.lcm...")
    lcm_gen, output, sources = sys.argv[1], sys.argv[2], sorted(sys.argv[3:])
    run = subprocess.run([lcm_gen, "-d", *sources], capture_output=True, text=True)
    if run.returncode != 0:
        fail(f"`{lcm_gen} -d` failed:\n{run.stdout}{run.stderr}")
    structs = parse(run.stdout)
    if not structs:
        fail("`lcm-gen -d` printed no struct")
    resolve(structs)
    text = generate(structs, [s.rsplit("/", 1)[-1] for s in sources])
    with open(output, "w", encoding="utf-8") as out:
        out.write(text)


if __name__ == "__main__":
    main()
