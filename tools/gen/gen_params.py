#!/usr/bin/env python3
"""Generates the firmware parameter code and docs from firmware/runtime/params.json.

  gen_params.py SCHEMA --out-dir DIR     writes, under DIR (only files whose text changed):
      hal/base/param_defaults.hpp         every default as a constexpr constant (gk::param_defaults::<group>)
      firmware/runtime/params_struct.hpp  the Params struct and its group structs
      firmware/runtime/params_table.cpp   the ParamDesc table and validate_ranges()
      firmware/runtime/params_configs.hpp/.cpp   the config builders: driver and module configs from Params
  gen_params.py SCHEMA --doc FILE --check   exit 1 if FILE's parameter table differs from the schema
  gen_params.py SCHEMA --doc FILE --write   rewrites FILE's parameter table
The docs table sits between the lines DOC_BEGIN and DOC_END.
"""
import argparse
import json
import pathlib
import sys

DOC_BEGIN = "<!-- parameter table: generated from firmware/runtime/params.json -->"
DOC_END = "<!-- end of parameter table -->"
SCALAR_CPP = {"float": "double", "int": "std::int32_t", "bool": "bool", "hex": "std::uint8_t"}
PARAM_TYPE = {"float": "kFloat", "int": "kInt", "bool": "kBool", "hex": "kHex"}
KEYS = {"name", "type", "count", "cpp_type", "unit", "min", "max", "default", "help", "note"}


class SchemaError(Exception):
    pass


def load(path):
    schema = json.loads(pathlib.Path(path).read_text())
    return load_groups(schema), load_configs(schema)


CONVERSIONS = {"": "{src}", "ms": "ms({src})", "joint_vec": "to_joint_vec({src})"}
CASTS = {"std::uint8_t", "std::uint16_t", "std::uint32_t", "std::int32_t"}


def load_configs(schema):
    names = {f"{g['name']}.{p['name']}" for g in schema["groups"] for p in g["params"]}
    configs = schema.get("configs", [])
    for c in configs:
        for f in c["fields"]:
            where = f"configs {c['function']}.{f['field']}"
            if f["from"] not in names:
                raise SchemaError(f"{where}: from {f['from']!r} is not a parameter")
            unknown = set(f) - {"field", "from", "as", "own_default"}
            if unknown:
                raise SchemaError(f"{where}: unknown schema keys {sorted(unknown)}")
            conv = f.get("as", "")
            if conv not in CONVERSIONS and conv not in CASTS:
                raise SchemaError(f"{where}: as {conv!r} is not one of {sorted(CONVERSIONS) + sorted(CASTS)}")
    return configs


def load_groups(schema):
    groups = []
    for g in schema["groups"]:
        params = []
        for p in g["params"]:
            full = f"{g['name']}.{p['name']}"
            unknown = set(p) - KEYS
            if unknown:
                raise SchemaError(f"{full}: unknown schema keys {sorted(unknown)}")
            if p["type"] not in SCALAR_CPP:
                raise SchemaError(f"{full}: type {p['type']!r} is not one of {sorted(SCALAR_CPP)}")
            count = p.get("count", 1)
            if p["type"] == "bool":
                lo, hi = 0, 1
            elif p["type"] == "hex":
                lo, hi = 0, 255
            else:
                lo, hi = p["min"], p["max"]
            default = p["default"]
            if p["type"] == "hex":
                if not isinstance(default, str) or len(default) != 2 * count:
                    raise SchemaError(f"{full}: default must be {2 * count} hex digits")
                values = [int(default[2 * i:2 * i + 2], 16) for i in range(count)]
            elif count > 1:
                if not isinstance(default, list) or len(default) != count:
                    raise SchemaError(f"{full}: default must be an array of {count}")
                values = default
            else:
                values = [default]
            for v in values:
                if isinstance(v, bool) != (p["type"] == "bool"):
                    raise SchemaError(f"{full}: default {v!r} does not match type {p['type']}")
                if p["type"] == "int" and not isinstance(v, int):
                    raise SchemaError(f"{full}: default {v!r} is not an integer")
                if not lo <= v <= hi:
                    raise SchemaError(f"{full}: default {v!r} outside {lo}..{hi}")
            params.append(dict(p, full=full, count=count, lo=lo, hi=hi, values=values))
        groups.append(dict(g, params=params))
    return groups


def struct_name(group):
    return "".join(part.capitalize() for part in group.split("_")) + "Params"


def cpp_number(v, kind):
    if kind == "bool":
        return "true" if v else "false"
    if kind in ("int", "hex"):
        return f"0x{v:02x}" if kind == "hex" else str(int(v))
    text = repr(float(v))
    return text


def cpp_type(p):
    base = SCALAR_CPP[p["type"]]
    if p["count"] == 1:
        return base
    return p.get("cpp_type", f"std::array<{base}, {p['count']}>")


def cpp_value(p):
    items = [cpp_number(v, p["type"]) for v in p["values"]]
    return items[0] if p["count"] == 1 else "{" + ", ".join(items) + "}"


def comment_lines(text, indent, width=110):
    words, lines, cur = text.split(), [], ""
    for w in words:
        if cur and len(indent) + 3 + len(cur) + 1 + len(w) > width:
            lines.append(cur)
            cur = w
        else:
            cur = f"{cur} {w}" if cur else w
    if cur:
        lines.append(cur)
    return [f"{indent}// {line}" for line in lines]


HEADER = "// Generated by tools/gen/gen_params.py from firmware/runtime/params.json: edit the schema, not this file.\n"


def gen_defaults(groups):
    out = [HEADER + "#pragma once", "// Default of every firmware parameter (gk::param_defaults::<group>::<name>), in the",
           "// parameter's unit. Driver and control configs that mirror a parameter take their default from here.",
           "", "#include <array>", "#include <cstdint>", "", "namespace gk::param_defaults {", ""]
    for g in groups:
        out.append(f"namespace {g['name']} {{")
        for p in g["params"]:
            t = SCALAR_CPP[p["type"]] if p["count"] == 1 else f"std::array<{SCALAR_CPP[p['type']]}, {p['count']}>"
            unit = f"  // {p['unit']}" if p["unit"] else ""
            out.append(f"inline constexpr {t} {p['name']}{'' if p['count'] > 1 else ' ='} {cpp_value(p)};{unit}")
        out.append(f"}}  // namespace {g['name']}")
        out.append("")
    out.append("}  // namespace gk::param_defaults")
    return "\n".join(out) + "\n"


def gen_struct(groups):
    out = [HEADER + "#pragma once", "// The firmware parameter groups and Params (contract: firmware/runtime/params.hpp).", "",
           "#include <array>", "#include <cstdint>", "", '#include "hal/api/devices/arm.hpp"',
           '#include "hal/base/param_defaults.hpp"', "", "namespace gk::fw {", ""]
    for g in groups:
        if g.get("comment"):
            out.extend(comment_lines(g["comment"], ""))
        out.append(f"struct {struct_name(g['name'])} {{")
        for p in g["params"]:
            text = p.get("note") or p["help"]
            unit = f" [{p['unit']}]" if p["unit"] else ""
            out.extend(comment_lines(text + unit, "  "))
            out.append(f"  {cpp_type(p)} {p['name']}{{param_defaults::{g['name']}::{p['name']}}};")
        out.append("};")
        out.append("")
    out.append("struct Params {")
    for g in groups:
        out.append(f"  {struct_name(g['name'])} {g['name']};")
    out.append("};")
    out.append("")
    out.append("}  // namespace gk::fw")
    return "\n".join(out) + "\n"


def c_string(s):
    return json.dumps(s)


def c_double(v):
    return repr(float(v))


def gen_table(groups):
    out = [HEADER + '#include <cmath>', "#include <cstddef>", "#include <span>", "",
           '#include "firmware/runtime/params.hpp"', "", "namespace gk::fw {", "namespace {", "",
           "constexpr ParamDesc kTable[] = {"]
    for g in groups:
        for p in g["params"]:
            out.append(f"    {{{c_string(p['full'])}, {c_string(p['unit'])}, {c_string(p['help'])}, "
                       f"ParamType::{PARAM_TYPE[p['type']]}, {p['count']}, {c_double(p['lo'])}, {c_double(p['hi'])}, "
                       f"offsetof(Params, {p['full']})}},")
    out += ["};", "",
            "ParamError range_error(const char* field, const char* reason, double value, int index) {",
            "  ParamError e;", "  e.field = field;", "  e.reason = reason;", "  e.value = value;", "  e.index = index;",
            "  return e;", "}", "",
            "// Empty reason when `v` is finite and inside lo..hi.",
            "const char* range_reason(double v, double lo, double hi) {",
            "  if (!std::isfinite(v)) return \"not a finite number\";",
            "  if (v < lo) return \"below minimum\";", "  if (v > hi) return \"above maximum\";", "  return \"\";", "}",
            "", "}  // namespace", "",
            "std::span<const ParamDesc> param_table() {", "  return std::span<const ParamDesc>(kTable);", "}", "",
            "ParamError validate_ranges(const Params& p) {", "  const char* why = \"\";"]
    for g in groups:
        for p in g["params"]:
            if p["type"] == "bool":
                continue  # a bool holds 0 or 1 by construction
            lo, hi = c_double(p["lo"]), c_double(p["hi"])
            ref = f"p.{p['full']}"
            if p["count"] == 1:
                out.append(f"  if (*(why = range_reason(static_cast<double>({ref}), {lo}, {hi})))")
                out.append(f"    return range_error({c_string(p['full'])}, why, static_cast<double>({ref}), -1);")
            else:
                out.append(f"  for (std::size_t i = 0; i < {p['count']}; ++i) {{")
                out.append(f"    const double v = static_cast<double>({ref}[i]);")
                out.append(f"    if (*(why = range_reason(v, {lo}, {hi})))")
                out.append(f"      return range_error({c_string(p['full'])}, why, v, static_cast<int>(i));")
                out.append("  }")
    out += ["  return ParamError{};", "}", "", "}  // namespace gk::fw"]
    return "\n".join(out) + "\n"


def convert(field):
    src = f"p.{field['from']}"
    conv = field.get("as", "")
    return f"static_cast<{conv}>({src})" if conv in CASTS else CONVERSIONS[conv].format(src=src)


def gen_configs_hpp(configs):
    headers = sorted({c["header"] for c in configs} | {"firmware/runtime/params.hpp"})
    out = [HEADER + "#pragma once",
           "// Config builders: each returns its driver or module config with every field that is a firmware",
           "// parameter filled from `p` (unit conversions included); other fields keep their defaults and the",
           "// caller sets what is derived (periods, watch tables). Configure-time, allocation-free.", ""]
    out += [f'#include "{h}"' for h in headers]
    out += ["", "namespace gk::fw {", ""]
    for c in configs:
        out.append(f"{c['type']} {c['function']}(const Params& p);")
    out += ["", "// X(function, field, parameter) for every field a builder fills whose default in its config struct",
            "// is the parameter's default (all but the schema's own_default fields; a test walks it).",
            "#define GK_PARAM_CONFIG_DEFAULTS(X) \\"]
    rows = [f"  X({c['function']}, {f['field']}, {f['from']})" for c in configs for f in c["fields"]
            if "own_default" not in f]
    out += [r + " \\" for r in rows[:-1]] + [rows[-1]]
    out += ["", "}  // namespace gk::fw"]
    return "\n".join(out) + "\n"


def gen_configs_cpp(configs):
    out = [HEADER + '#include "firmware/runtime/params_configs.hpp"', "",
           '#include "firmware/runtime/conversions.hpp"', "", "namespace gk::fw {", ""]
    for c in configs:
        out.append(f"{c['type']} {c['function']}(const Params& p) {{")
        out.append(f"  {c['type']} c;")
        for f in c["fields"]:
            out.append(f"  c.{f['field']} = {convert(f)};")
        out.append("  return c;")
        out.append("}")
        out.append("")
    out.append("}  // namespace gk::fw")
    return "\n".join(out) + "\n"


def fmt_g(v):
    return str(v) if isinstance(v, int) else "%g" % v


def doc_table(groups):
    rows = ["| parameter | type | unit | range | default | meaning |", "|---|---|---|---|---|---|"]
    for g in groups:
        for p in g["params"]:
            t = p["type"] if p["count"] == 1 or p["type"] == "hex" else f"{p['type']}[{p['count']}]"
            unit = p["unit"] or "-"
            if p["type"] == "bool":
                rng = "-"
            elif p["type"] == "hex":
                rng = f"{2 * p['count']} hex digits"
            else:
                rng = f"{fmt_g(p['lo'])} .. {fmt_g(p['hi'])}"
            if p["type"] == "bool":
                default = "true" if p["values"][0] else "false"
            elif p["type"] == "hex":
                default = f"`{p['default']}`"
            elif p["count"] == 1:
                default = fmt_g(p["values"][0])
            else:
                shown = [fmt_g(v) for v in p["values"][:6]]
                default = "[" + ", ".join(shown) + (", ...]" if p["count"] > 6 else "]")
            rows.append(f"| `{p['full']}` | {t} | {unit} | {rng} | {default} | {p['help']} |")
    return "\n".join(rows) + "\n"


def splice_doc(text, table):
    if DOC_BEGIN not in text or DOC_END not in text:
        raise SchemaError(f"the document has no '{DOC_BEGIN}' ... '{DOC_END}' section")
    head, rest = text.split(DOC_BEGIN, 1)
    _, tail = rest.split(DOC_END, 1)
    return f"{head}{DOC_BEGIN}\n{table}{DOC_END}{tail}"


def write_if_changed(path, text):
    path.parent.mkdir(parents=True, exist_ok=True)
    if not path.exists() or path.read_text() != text:
        path.write_text(text)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("schema")
    ap.add_argument("--out-dir")
    ap.add_argument("--doc")
    mode = ap.add_mutually_exclusive_group()
    mode.add_argument("--check", action="store_true")
    mode.add_argument("--write", action="store_true")
    args = ap.parse_args()
    try:
        groups, configs = load(args.schema)
        if args.out_dir:
            out = pathlib.Path(args.out_dir)
            write_if_changed(out / "hal/base/param_defaults.hpp", gen_defaults(groups))
            write_if_changed(out / "firmware/runtime/params_struct.hpp", gen_struct(groups))
            write_if_changed(out / "firmware/runtime/params_table.cpp", gen_table(groups))
            write_if_changed(out / "firmware/runtime/params_configs.hpp", gen_configs_hpp(configs))
            write_if_changed(out / "firmware/runtime/params_configs.cpp", gen_configs_cpp(configs))
        if args.doc:
            doc = pathlib.Path(args.doc)
            text = doc.read_text()
            wanted = splice_doc(text, doc_table(groups))
            if args.write:
                write_if_changed(doc, wanted)
            elif text != wanted:
                print(f"{doc}: the parameter table differs from {args.schema}; run "
                      f"tools/gen/gen_params.py {args.schema} --doc {doc} --write", file=sys.stderr)
                return 1
    except (SchemaError, KeyError, ValueError) as e:
        print(f"{args.schema}: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
