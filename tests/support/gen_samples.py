#!/usr/bin/env python3
"""Generates test samples of every topic type, for both DDS vendors, from the project's own sources.

Reads idl/roach.idl (every struct and enum), common/dds/include/roachlab/dds/topics.hpp (topic
name, type and QoS role) and deploy/qos/roachlab_qos.xml (each role's writer and reader QoS), and
writes two headers with the same logic in two APIs:

  samples_cyclone.h   C, Cyclone DDS types from Cyclone's idlc: fill_<T>(T*, seed),
                      print_<T>(buf*, const T*), the topic table and each role's QoS
  samples_fastdds.hpp C++, Fast DDS types from fastddsgen: the same fill / print functions and a
                      for_each_topic() over roachlab::dds::topics

fill_<T> sets every field of a sample from a 64-bit seed (integers over their full width, exact
binary fractions for floating point, strings and sequences of varying length up to their bound),
and print_<T> prints every field as name=value, so that a sample written by one vendor and read
by the other prints the same line only if every field crossed the wire intact (tests/interop), and
the serialised bytes of fixed seeds are a golden record of the wire format (tests/unit/dds). Because
the code is generated from the IDL, a new field or topic is covered without editing the tests.

usage: gen_samples.py <roach.idl> <topics.hpp> <qos.xml> <out_dir>
"""
import re
import sys
import xml.etree.ElementTree as ET

PRIMS = {
    # idl type: (C type, C++ type, bits, signed, printf format, printf cast)
    "boolean": ("bool", "bool", 1, False, "%d", "int"),
    "octet": ("uint8_t", "uint8_t", 8, False, "%02x", "unsigned"),
    "short": ("int16_t", "int16_t", 16, True, "%d", "int"),
    "unsigned short": ("uint16_t", "uint16_t", 16, False, "%u", "unsigned"),
    "long": ("int32_t", "int32_t", 32, True, "%ld", "long"),
    "unsigned long": ("uint32_t", "uint32_t", 32, False, "%lu", "unsigned long"),
    "long long": ("int64_t", "int64_t", 64, True, "%lld", "long long"),
    "unsigned long long": ("uint64_t", "uint64_t", 64, False, "%llu", "unsigned long long"),
    "float": ("float", "float", 32, True, "%.9g", "double"),
    "double": ("double", "double", 64, True, "%.17g", "double"),
}
# Strings are filled up to their bound; sequences up to this many elements (or their bound if
# smaller, so that most bounds are reached), octet sequences up to OCTET_MAX bytes.
SEQ_MAX = 64
KEY_VALUES = 12
OCTET_MAX = 300


def fail(msg):
    sys.stderr.write("gen_samples.py: %s\n" % msg)
    sys.exit(1)


def parse_idl(text):
    text = re.sub(r"//[^\n]*", "", text)
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    m = re.search(r"module\s+(\w+)\s*\{(.*)\}\s*;", text, flags=re.S)
    if not m:
        fail("no module in the IDL")
    module, body = m.group(1), m.group(2)
    enums = {}
    for em in re.finditer(r"enum\s+(\w+)\s*\{([^}]*)\}\s*;", body):
        enums[em.group(1)] = [e.strip() for e in em.group(2).split(",") if e.strip()]
    structs = {}
    order = []
    for sm in re.finditer(r"struct\s+(\w+)\s*\{([^}]*)\}\s*;", body):
        members = []
        for decl in sm.group(2).split(";"):
            is_key = "@key" in decl
            decl = " ".join(decl.replace("@key", "").split())
            if not decl:
                continue
            mm = re.fullmatch(r"(.+?)\s+(\w+)", decl)
            if not mm:
                fail("cannot read member '%s' of %s" % (decl, sm.group(1)))
            t = parse_type(mm.group(1), enums)
            if is_key:
                t = t + ("key",)
            members.append((t, mm.group(2)))
        structs[sm.group(1)] = members
        order.append(sm.group(1))
    for s in order:
        for t, n in structs[s]:
            check_type(t[:-1] if t[-1] == "key" else t, structs, enums, "%s.%s" % (s, n))
    return module, enums, structs, order


def parse_type(t, enums):
    t = " ".join(t.replace("< ", "<").replace(" >", ">").split())
    m = re.fullmatch(r"sequence<\s*(.+?)\s*,\s*(\d+)\s*>", t)
    if m:
        return ("seq", parse_type(m.group(1), enums), int(m.group(2)))
    m = re.fullmatch(r"string<\s*(\d+)\s*>", t)
    if m:
        return ("string", int(m.group(1)))
    if t in PRIMS:
        return ("prim", t)
    if t in enums:
        return ("enum", t)
    return ("struct", t)


def check_type(t, structs, enums, where):
    if t[0] == "seq":
        if t[1][0] in ("seq", "string"):
            fail("%s: sequences of sequences or strings are not supported" % where)
        check_type(t[1], structs, enums, where)
    elif t[0] == "struct" and t[1] not in structs:
        fail("%s: unknown type %s" % (where, t[1]))


def parse_topics(text):
    topics = []
    # The X-macro list ROACHLAB_DDS_TOPICS: X(constant, Type, "name", "role").
    for m in re.finditer(
            r"X\((k\w+),\s*(\w+),\s*\"([^\"]+)\"\s*,\s*\"([^\"]+)\"\s*\)", text):
        topics.append({"type": m.group(2), "const": m.group(1), "name": m.group(3),
                       "role": m.group(4)})
    if not topics:
        fail("no topics found in topics.hpp")
    return topics


def duration_ns(node):
    if node is None:
        return None
    sec = node.findtext("sec")
    nsec = node.findtext("nanosec") or "0"
    if sec in ("DURATION_INFINITY", None):
        return None
    return int(sec) * 1000000000 + int(nsec)


def parse_qos(path, roles):
    ns_strip = lambda tag: tag.split("}", 1)[-1]
    root = ET.parse(path).getroot()
    for el in root.iter():
        el.tag = ns_strip(el.tag)
    out = {}
    for role in roles:
        for side, tag in (("writer", "data_writer"), ("reader", "data_reader")):
            prof = None
            for p in root.iter(tag):
                if p.get("profile_name") == "%s.%s" % (role, side):
                    prof = p
            if prof is None:
                fail("QoS profile %s.%s not in %s" % (role, side, path))
            q = prof.find("qos")
            if q is None:
                q = ET.Element("qos")
            hist = prof.find("topic/historyQos")
            live = q.find("liveliness")
            out[(role, side)] = {
                "reliable": (q.findtext("reliability/kind") or "RELIABLE") == "RELIABLE",
                "transient_local": (q.findtext("durability/kind") or "VOLATILE") == "TRANSIENT_LOCAL",
                "deadline_ns": duration_ns(q.find("deadline/period")),
                "lifespan_ns": duration_ns(q.find("lifespan/duration")),
                "liveliness": None if live is None else live.findtext("kind"),
                "lease_ns": None if live is None else duration_ns(live.find("lease_duration")),
                "exclusive": (q.findtext("ownership/kind") or "SHARED") == "EXCLUSIVE",
                "strength": int(q.findtext("ownershipStrength/value") or 0),
                "depth": int(hist.findtext("depth")) if hist is not None and hist.findtext("depth") else 1,
            }
    return out


# ------------------------------------------------------------------------------ code generation

COMMON = r"""
/* SplitMix64-style mixing of a seed with a member index: the same value in C and C++. */
static inline uint64_t interop_mix(uint64_t seed, uint64_t index) {
  uint64_t x = seed + 0x9E3779B97F4A7C15ull * (index + 1u);
  x ^= x >> 30;
  x *= 0xBF58476D1CE4E5B9ull;
  x ^= x >> 27;
  x *= 0x94D049BB133111EBull;
  x ^= x >> 31;
  return x;
}
/* Exact binary fractions, so that printing cannot differ between the two sides. */
static inline double interop_double(uint64_t u) {
  return (double)(int64_t)(u >> 20) / 1048576.0;
}
static inline float interop_float(uint64_t u) {
  return (float)((int32_t)(u & 0xFFFFFFu) - 0x800000) / 256.0f;
}
"""


def leaf_value(t, u, enums, lang, module):
    """Expression of type t from the 64-bit expression u."""
    kind = t[0]
    if kind == "prim":
        name = t[1]
        ctype = PRIMS[name][0 if lang == "c" else 1]
        if name == "boolean":
            return "(((%s) & 1u) != 0)" % u
        if name == "float":
            return "interop_float(%s)" % u
        if name == "double":
            return "interop_double(%s)" % u
        return "(%s)(%s)" % (ctype, u)
    if kind == "enum":
        n = len(enums[t[1]])
        if lang == "c":
            return "(%s_%s)((%s) %% %du)" % (module, t[1], u, n)
        return "static_cast<%s::%s>((%s) %% %du)" % (module, t[1], u, n)
    raise AssertionError(t)


def print_leaf(t, expr, name, lang):
    """Statement printing ' name=value' (name may be empty inside sequences)."""
    kind = t[0]
    prefix = (" %s=" % name) if name else " "
    if kind == "prim":
        fmt, cast = PRIMS[t[1]][4], PRIMS[t[1]][5]
        return 'interop_printf(out, "%s%s", (%s)(%s));' % (prefix, fmt, cast, expr)
    if kind == "enum":
        return 'interop_printf(out, "%s%%d", (int)(%s));' % (prefix, expr)
    raise AssertionError(t)


def c_seq_type(elem, module):
    if elem[0] == "prim":
        return "dds_sequence_" + {"octet": "octet", "unsigned short": "uint16", "short": "int16",
                                  "unsigned long": "uint32", "long": "int32", "float": "float",
                                  "double": "double", "boolean": "bool", "long long": "int64",
                                  "unsigned long long": "uint64"}[elem[1]]
    return "dds_sequence_%s_%s" % (module, elem[1])


def c_elem_type(elem, module):
    if elem[0] == "prim":
        return PRIMS[elem[1]][0]
    return "%s_%s" % (module, elem[1])


def gen_struct(sname, members, enums, lang, module):
    L = []
    T = ("%s_%s" % (module, sname)) if lang == "c" else ("%s::%s" % (module, sname))
    L.append("static void fill_%s(%s* s, uint64_t seed) {" % (sname, T))
    for i, (t, n) in enumerate(members):
        u = "interop_mix(seed, %du)" % i
        if t[-1] == "key":
            # Keys take one of KEY_VALUES values: more instances than Fast DDS's default limit of
            # 10, which the QoS XML raises (a lab streams more rigid bodies, services, robots).
            # Round robin over the seed (the round number for a topic's sample), so that every
            # value occurs once the rounds reach KEY_VALUES.
            u = "(seed %% %du + 1u)" % KEY_VALUES
            t = t[:-1]
        if lang == "c":
            acc = "s->%s" % n
        else:
            acc = "s->%s()" % n
        if t[0] in ("prim", "enum"):
            v = leaf_value(t, u, enums, lang, module)
            L.append("  %s = %s;" % (acc, v) if lang == "c" else "  s->%s(%s);" % (n, v))
        elif t[0] == "struct":
            L.append("  fill_%s(&%s, %s);" % (t[1], acc, u))
        elif t[0] == "string":
            bound = t[1]
            L.append("  {")
            L.append("    const uint64_t u = %s;" % u)
            L.append("    char text[%d];" % (bound + 1))
            L.append("    const unsigned len = (unsigned)(u %% %du);" % (bound + 1))
            L.append("    for (unsigned k = 0; k < len; ++k)")
            L.append("      text[k] = (char)('a' + (unsigned)(interop_mix(u, k) % 26u));")
            L.append("    text[len] = 0;")
            if lang == "c":
                L.append("    memcpy(%s, text, len + 1);" % acc)
            else:
                L.append("    %s = text;" % acc)
            L.append("  }")
        elif t[0] == "seq":
            elem, bound = t[1], t[2]
            cap = min(bound, OCTET_MAX if elem == ("prim", "octet") else SEQ_MAX)
            L.append("  {")
            L.append("    const uint64_t u = %s;" % u)
            L.append("    const unsigned len = (unsigned)(u %% %du);" % (cap + 1))
            if lang == "c":
                et = c_elem_type(elem, module)
                L.append("    %s._maximum = len;" % acc)
                L.append("    %s._length = len;" % acc)
                L.append("    %s._buffer = len ? (%s*)dds_alloc(len * sizeof(%s)) : NULL;"
                         % (acc, et, et))
                L.append("    %s._release = true;" % acc)
                ref = "%s._buffer[k]" % acc
            else:
                L.append("    %s.resize(len);" % acc)
                ref = "%s[k]" % acc
            L.append("    for (unsigned k = 0; k < len; ++k) {")
            ue = "interop_mix(u, k + 1u)"
            if elem[0] == "struct":
                L.append("      fill_%s(&%s, %s);" % (elem[1], ref, ue))
            else:
                L.append("      %s = %s;" % (ref, leaf_value(elem, ue, enums, lang, module)))
            L.append("    }")
            L.append("  }")
    L.append("}")
    L.append("")
    L.append("static void print_%s(interop_buf* out, const %s* s) {" % (sname, T))
    for t, n in members:
        if t[-1] == "key":
            t = t[:-1]
        acc = ("s->%s" % n) if lang == "c" else ("s->%s()" % n)
        if t[0] in ("prim", "enum"):
            L.append("  " + print_leaf(t, acc, n, lang))
        elif t[0] == "struct":
            L.append('  interop_printf(out, " %s={");' % n)
            L.append("  print_%s(out, &%s);" % (t[1], acc))
            L.append('  interop_printf(out, " }");')
        elif t[0] == "string":
            cs = acc if lang == "c" else "%s.c_str()" % acc
            L.append('  interop_printf(out, " %s=\\"%%s\\"", %s);' % (n, cs))
        elif t[0] == "seq":
            elem = t[1]
            if lang == "c":
                ln, ref = "%s._length" % acc, "%s._buffer[k]" % acc
            else:
                ln, ref = "(unsigned)%s.size()" % acc, "%s[k]" % acc
            L.append('  interop_printf(out, " %s=[%%u:", (unsigned)%s);' % (n, ln))
            L.append("  for (unsigned k = 0; k < (unsigned)%s; ++k) {" % ln)
            if elem[0] == "struct":
                L.append('    interop_printf(out, " {");')
                L.append("    print_%s(out, &%s);" % (elem[1], ref))
                L.append('    interop_printf(out, " }");')
            elif elem == ("prim", "octet"):
                L.append('    interop_printf(out, "%%02x", (unsigned)%s);' % ref)
            else:
                L.append("    " + print_leaf(elem, ref, "", lang))
            L.append("  }")
            L.append('  interop_printf(out, " ]");')
    L.append("}")
    L.append("")
    return "\n".join(L)


def dep_order(structs, order):
    done, out = set(), []

    def visit(s):
        if s in done:
            return
        for t, _ in structs[s]:
            inner = t[1] if t[0] == "seq" else t
            if inner[0] == "struct":
                visit(inner[1])
        done.add(s)
        out.append(s)

    for s in order:
        visit(s)
    return out


def c_duration(ns):
    return "DDS_INFINITY" if ns is None else "(dds_duration_t)%dLL" % ns


def gen_c_qos(role, side, q):
    L = ["static dds_qos_t* qos_%s_%s(void) {" % (role, side), "  dds_qos_t* q = dds_create_qos();"]
    L.append("  dds_qset_reliability(q, %s, DDS_MSECS(100));"
             % ("DDS_RELIABILITY_RELIABLE" if q["reliable"] else "DDS_RELIABILITY_BEST_EFFORT"))
    L.append("  dds_qset_durability(q, %s);"
             % ("DDS_DURABILITY_TRANSIENT_LOCAL" if q["transient_local"] else "DDS_DURABILITY_VOLATILE"))
    if side == "reader":
        # The receiving side keeps every sample (history does not take part in QoS matching).
        L.append("  dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);")
    else:
        L.append("  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, %d);" % q["depth"])
    if q["deadline_ns"] is not None:
        L.append("  dds_qset_deadline(q, %s);" % c_duration(q["deadline_ns"]))
    if side == "writer" and q["lifespan_ns"] is not None:
        L.append("  dds_qset_lifespan(q, %s);" % c_duration(q["lifespan_ns"]))
    if q["liveliness"]:
        kind = {"AUTOMATIC": "DDS_LIVELINESS_AUTOMATIC",
                "MANUAL_BY_PARTICIPANT": "DDS_LIVELINESS_MANUAL_BY_PARTICIPANT",
                "MANUAL_BY_TOPIC": "DDS_LIVELINESS_MANUAL_BY_TOPIC"}[q["liveliness"]]
        L.append("  dds_qset_liveliness(q, %s, %s);" % (kind, c_duration(q["lease_ns"])))
    if q["exclusive"]:
        L.append("  dds_qset_ownership(q, DDS_OWNERSHIP_EXCLUSIVE);")
        if side == "writer":
            L.append("  dds_qset_ownership_strength(q, %d);" % q["strength"])
    L.append("  return q;")
    L.append("}")
    return "\n".join(L)


PRINTF_C = r"""
typedef struct interop_buf {
  char* text;
  size_t len, cap;
} interop_buf;

static void interop_printf(interop_buf* out, const char* fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  va_list ap2;
  va_copy(ap2, ap);
  const int n = vsnprintf(NULL, 0, fmt, ap);
  va_end(ap);
  if (n > 0) {
    if (out->len + (size_t)n + 1 > out->cap) {
      size_t cap = out->cap ? out->cap : 256;
      while (out->len + (size_t)n + 1 > cap) cap *= 2;
      out->text = (char*)realloc(out->text, cap);
      if (!out->text) abort();
      out->cap = cap;
    }
    vsnprintf(out->text + out->len, (size_t)n + 1, fmt, ap2);
    out->len += (size_t)n;
  }
  va_end(ap2);
}
"""

PRINTF_CPP = r"""
struct interop_buf {
  std::string text;
};

#if defined(__GNUC__)
__attribute__((format(printf, 2, 3)))
#endif
inline void interop_printf(interop_buf* out, const char* fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  va_list ap2;
  va_copy(ap2, ap);
  const int n = std::vsnprintf(nullptr, 0, fmt, ap);
  va_end(ap);
  if (n > 0) {
    const std::size_t at = out->text.size();
    out->text.resize(at + static_cast<std::size_t>(n) + 1);
    std::vsnprintf(&out->text[at], static_cast<std::size_t>(n) + 1, fmt, ap2);
    out->text.resize(at + static_cast<std::size_t>(n));
  }
  va_end(ap2);
}
"""


def main():
    if len(sys.argv) != 5:
        fail("usage: gen_samples.py <roach.idl> <topics.hpp> <qos.xml> <out_dir>")
    idl_path, topics_path, qos_path, out_dir = sys.argv[1:]
    module, enums, structs, order = parse_idl(open(idl_path).read())
    topics = parse_topics(open(topics_path).read())
    for t in topics:
        if t["type"] not in structs:
            fail("topic %s has type %s, not in the IDL" % (t["name"], t["type"]))
    roles = sorted({t["role"] for t in topics})
    qos = parse_qos(qos_path, roles)
    structs_sorted = dep_order(structs, order)
    header = ("/* Generated by tests/support/gen_samples.py from %s, %s and %s. Do not edit. */\n"
              % ("idl/roach.idl", "dds/topics.hpp", "roachlab_qos.xml"))

    # ---- C (Cyclone DDS)
    c = [header, "#pragma once", "#include <stdarg.h>", "#include <stdbool.h>", "#include <stdint.h>",
         "#include <stdio.h>", "#include <stdlib.h>", "#include <string.h>", '#include "dds/dds.h"',
         '#include "roach.h"', PRINTF_C, COMMON]
    for s in structs_sorted:
        c.append(gen_struct(s, structs[s], enums, "c", module))
    for role in roles:
        for side in ("writer", "reader"):
            c.append(gen_c_qos(role, side, qos[(role, side)]))
    c.append("")
    for t in topics:
        ty = t["type"]
        c.append("static void fill_any_%s(void* s, uint64_t seed) { fill_%s((%s_%s*)s, seed); }"
                 % (ty, ty, module, ty))
        c.append("static void print_any_%s(interop_buf* o, const void* s) { print_%s(o, (const %s_%s*)s); }"
                 % (ty, ty, module, ty))
    c.append("""
typedef struct interop_topic {
  const char* name;       /* DDS topic name */
  const char* type;       /* IDL type name, first word of every printed line */
  const dds_topic_descriptor_t* descriptor;
  size_t size;            /* sizeof the C sample */
  dds_qos_t* (*writer_qos)(void);
  dds_qos_t* (*reader_qos)(void);
  void (*fill)(void*, uint64_t);
  void (*print)(interop_buf*, const void*);
} interop_topic;
""")
    c.append("#define INTEROP_TOPIC_COUNT %d" % len(topics))
    c.append("static const interop_topic interop_topics[INTEROP_TOPIC_COUNT] = {")
    for t in topics:
        ty = t["type"]
        c.append('  {"%s", "%s", &%s_%s_desc, sizeof(%s_%s), qos_%s_writer, qos_%s_reader, '
                 "fill_any_%s, print_any_%s},"
                 % (t["name"], ty, module, ty, module, ty, t["role"], t["role"], ty, ty))
    c.append("};")
    open("%s/samples_cyclone.h" % out_dir, "w").write("\n".join(c) + "\n")

    # ---- C++ (Fast DDS)
    x = [header, "#pragma once", "#include <cstdarg>", "#include <cstdint>", "#include <cstdio>",
         "#include <string>", '#include "roach.h"', '#include "roachlab/dds/topics.hpp"',
         "namespace roachlab::interop {", PRINTF_CPP, COMMON.replace("static inline", "inline")]
    for s in structs_sorted:
        x.append(gen_struct(s, structs[s], enums, "cpp", module).replace("static void", "inline void"))
    x.append("// f(topic, type name, fill, print) for every topic of roachlab::dds::topics.")
    x.append("template <class F>\ninline void for_each_topic(F&& f) {")
    for t in topics:
        ty = t["type"]
        x.append('  f(roachlab::dds::topics::%s, "%s", &fill_%s, &print_%s);' % (t["const"], ty, ty, ty))
    x.append("}")
    x.append("inline constexpr int kTopicCount = %d;" % len(topics))
    x.append("}  // namespace roachlab::interop")
    open("%s/samples_fastdds.hpp" % out_dir, "w").write("\n".join(x) + "\n")


if __name__ == "__main__":
    main()
