// The NPY structured-array layout of steps.npy: fields, rows, the header and its Python-literal
// dictionary (written and parsed).

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <unordered_set>

#include "dataset_format.hpp"
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
              "the data set writer stores host floats as little-endian NPY fields");

namespace roachlab::data::detail {

// ---- field layout ---------------------------------------------------------------------------

std::vector<Field> fields_for(int feature_dim) {
  std::vector<Field> f;
  f.push_back({"t", "<f8", 8});
  f.push_back({"rollout", "<i4", 4});
  f.push_back({"step", "<i4", 4});
  f.push_back({"terrain", "<i4", 4});
  for (int i = 0; i < state::kStateDim; ++i)
    f.push_back({std::string("s_") + state::state_name(i), "<f8", 8});
  f.push_back({"a_left", "<f8", 8});
  f.push_back({"a_right", "<f8", 8});
  for (int i = 0; i < feature_dim; ++i)
    f.push_back({"f_" + std::to_string(i), "<f4", 4});
  return f;
}

std::size_t row_size(int feature_dim) {
  return 8 + 3 * 4 + state::kStateDim * 8 + state::kActionDim * 8 +
         static_cast<std::size_t>(feature_dim) * 4;
}

void encode_row(std::uint8_t* out, double t, std::int32_t rollout, std::int32_t step,
                std::int32_t terrain, const state::State& s, const state::Action& a,
                const float* features, int feature_dim) {
  std::memcpy(out, &t, 8);
  std::memcpy(out + 8, &rollout, 4);
  std::memcpy(out + 12, &step, 4);
  std::memcpy(out + 16, &terrain, 4);
  std::memcpy(out + 20, s.data(), 8 * state::kStateDim);
  std::memcpy(out + 20 + 8 * state::kStateDim, a.data(), 8 * state::kActionDim);
  if (feature_dim > 0)
    std::memcpy(out + 20 + 8 * (state::kStateDim + state::kActionDim), features,
                4 * static_cast<std::size_t>(feature_dim));
}

// ---- NPY header -----------------------------------------------------------------------------

constexpr char kNpyMagic[] = "\x93NUMPY";
constexpr std::size_t kShapeDigits = 20;

std::string descr_text(const std::vector<Field>& fields) {
  std::string d = "[";
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (i)
      d += ", ";
    d += "('" + fields[i].name + "', '" + fields[i].descr + "')";
  }
  return d + "]";
}

std::string header_dict(const std::vector<Field>& fields, std::uint64_t rows) {
  return "{'descr': " + descr_text(fields) + ", 'fortran_order': False, 'shape': (" +
         std::to_string(rows) + ",), }";
}

// Total header size (magic + version + length + dict + padding + '\n'), a multiple of 64, with
// room for a 20-digit row count.
std::size_t header_total(const std::vector<Field>& fields) {
  const std::size_t dict = header_dict(fields, 0).size() - 1 + kShapeDigits;
  return (10 + dict + 1 + 63) / 64 * 64;
}

std::vector<std::uint8_t> make_header(const std::vector<Field>& fields, std::uint64_t rows) {
  const std::size_t total = header_total(fields);
  std::string dict = header_dict(fields, rows);
  const std::size_t hlen = total - 10;
  dict.append(hlen - 1 - dict.size(), ' ');
  dict += '\n';
  std::vector<std::uint8_t> h(total);
  std::memcpy(h.data(), kNpyMagic, 6);
  h[6] = 1;
  h[7] = 0;
  h[8] = static_cast<std::uint8_t>(hlen & 0xFF);
  h[9] = static_cast<std::uint8_t>(hlen >> 8);
  std::memcpy(h.data() + 10, dict.data(), dict.size());
  return h;
}

// A tiny parser for the Python literal of an NPY header: dicts, lists, tuples, strings,
// integers, True/False.
struct PyValue {
  enum class Kind { kString, kInt, kBool, kList, kDict } kind = Kind::kInt;
  std::string str;
  std::uint64_t integer = 0;
  bool boolean = false;
  std::vector<PyValue> items;                         // list / tuple
  std::vector<std::pair<std::string, PyValue>> dict;  // dict
};

class PyParser {
 public:
  PyParser(const std::string& s, const fs::path& file) : s_(s), file_(file) {}
  PyValue parse() {
    PyValue v = value(0);
    ws();
    if (p_ != s_.size())
      fail("unexpected text after the header dictionary");
    return v;
  }

 private:
  [[noreturn]] void fail(const std::string& m) const {
    throw DatasetError(Reason::kBadHeader, file_, "NPY header: " + m);
  }
  void ws() {
    while (p_ < s_.size() && (s_[p_] == ' ' || s_[p_] == '\n' || s_[p_] == '\t'))
      ++p_;
  }
  PyValue value(int depth) {
    if (depth > 8)
      fail("nested too deeply");
    ws();
    if (p_ >= s_.size())
      fail("ends early");
    const char c = s_[p_];
    PyValue v;
    if (c == '\'' || c == '"') {
      ++p_;
      const std::size_t end = s_.find(c, p_);
      if (end == std::string::npos)
        fail("unterminated string");
      v.kind = PyValue::Kind::kString;
      v.str = s_.substr(p_, end - p_);
      p_ = end + 1;
    } else if (c >= '0' && c <= '9') {
      v.kind = PyValue::Kind::kInt;
      std::size_t digits = 0;
      while (p_ < s_.size() && s_[p_] >= '0' && s_[p_] <= '9') {
        if (++digits > 19)
          fail("integer too large");
        v.integer = v.integer * 10 + static_cast<std::uint64_t>(s_[p_++] - '0');
      }
      if (p_ < s_.size() && s_[p_] == 'L')
        ++p_;
    } else if (s_.compare(p_, 4, "True") == 0 || s_.compare(p_, 5, "False") == 0) {
      v.kind = PyValue::Kind::kBool;
      v.boolean = s_[p_] == 'T';
      p_ += v.boolean ? 4 : 5;
    } else if (c == '[' || c == '(') {
      const char close = c == '[' ? ']' : ')';
      ++p_;
      v.kind = PyValue::Kind::kList;
      while (true) {
        ws();
        if (p_ < s_.size() && s_[p_] == close) {
          ++p_;
          break;
        }
        v.items.push_back(value(depth + 1));
        ws();
        if (p_ < s_.size() && s_[p_] == ',')
          ++p_;
        else if (p_ >= s_.size() || s_[p_] != close)
          fail("expected ',' or a closing bracket");
      }
    } else if (c == '{') {
      ++p_;
      v.kind = PyValue::Kind::kDict;
      while (true) {
        ws();
        if (p_ < s_.size() && s_[p_] == '}') {
          ++p_;
          break;
        }
        PyValue key = value(depth + 1);
        if (key.kind != PyValue::Kind::kString)
          fail("dictionary key is not a string");
        ws();
        if (p_ >= s_.size() || s_[p_] != ':')
          fail("expected ':'");
        ++p_;
        v.dict.emplace_back(key.str, value(depth + 1));
        ws();
        if (p_ < s_.size() && s_[p_] == ',')
          ++p_;
        else if (p_ >= s_.size() || s_[p_] != '}')
          fail("expected ',' or '}'");
      }
    } else {
      fail(std::string("unexpected character '") + c + "'");
    }
    return v;
  }
  const std::string& s_;
  const fs::path& file_;
  std::size_t p_ = 0;
};

// Parses the header at the start of `bytes` (at least the first 12 bytes must be present).
NpyHeader parse_header(const std::vector<std::uint8_t>& bytes, const fs::path& file) {
  if (bytes.size() < 10 || std::memcmp(bytes.data(), kNpyMagic, 6) != 0)
    throw DatasetError(Reason::kBadHeader, file, "not an NPY file (bad magic)");
  const int major = bytes[6];
  std::size_t hlen = 0, pre = 0;
  if (major == 1) {
    hlen = bytes[8] | (static_cast<std::size_t>(bytes[9]) << 8);
    pre = 10;
  } else if (major == 2 || major == 3) {
    if (bytes.size() < 12)
      throw DatasetError(Reason::kTruncated, file, "file ends inside the NPY header");
    hlen = bytes[8] | (static_cast<std::size_t>(bytes[9]) << 8) |
           (static_cast<std::size_t>(bytes[10]) << 16) |
           (static_cast<std::size_t>(bytes[11]) << 24);
    pre = 12;
  } else {
    throw DatasetError(
        Reason::kBadHeader, file,
        "unsupported NPY version " + std::to_string(major) + "." + std::to_string(bytes[7]));
  }
  if (bytes.size() < pre + hlen)
    throw DatasetError(Reason::kTruncated, file,
                       "file ends inside the NPY header (" + std::to_string(bytes.size()) +
                           " bytes, header needs " + std::to_string(pre + hlen) + ")");
  const std::string text(reinterpret_cast<const char*>(bytes.data() + pre), hlen);
  const PyValue v = PyParser(text, file).parse();
  if (v.kind != PyValue::Kind::kDict)
    throw DatasetError(Reason::kBadHeader, file, "NPY header is not a dictionary");
  NpyHeader h;
  h.total = pre + hlen;
  bool have_descr = false, have_order = false, have_shape = false;
  for (const auto& [key, val] : v.dict) {
    if (key == "descr") {
      if (val.kind != PyValue::Kind::kList)
        throw DatasetError(Reason::kLayoutMismatch, file,
                           "NPY descr is not a structured (record) type");
      for (const PyValue& item : val.items) {
        if (item.kind != PyValue::Kind::kList || item.items.size() != 2 ||
            item.items[0].kind != PyValue::Kind::kString ||
            item.items[1].kind != PyValue::Kind::kString)
          throw DatasetError(Reason::kLayoutMismatch, file,
                             "NPY descr has a field that is not a (name, scalar type) pair");
        h.fields.emplace_back(item.items[0].str, item.items[1].str);
      }
      have_descr = true;
    } else if (key == "fortran_order") {
      if (val.kind != PyValue::Kind::kBool || val.boolean)
        throw DatasetError(Reason::kBadHeader, file, "NPY fortran_order must be False");
      have_order = true;
    } else if (key == "shape") {
      if (val.kind != PyValue::Kind::kList || val.items.size() != 1 ||
          val.items[0].kind != PyValue::Kind::kInt)
        throw DatasetError(Reason::kBadHeader, file, "NPY shape must be a 1-D shape (N,)");
      h.rows = val.items[0].integer;
      have_shape = true;
    }
  }
  if (!have_descr || !have_order || !have_shape)
    throw DatasetError(Reason::kBadHeader, file,
                       "NPY header misses 'descr', 'fortran_order' or 'shape'");
  return h;
}

void check_fields(const NpyHeader& h, const std::vector<Field>& expected, const fs::path& file) {
  if (h.fields.size() != expected.size())
    throw DatasetError(Reason::kLayoutMismatch, file,
                       "steps.npy has " + std::to_string(h.fields.size()) +
                           " fields, meta.json's layout has " + std::to_string(expected.size()));
  for (std::size_t i = 0; i < expected.size(); ++i) {
    if (h.fields[i].first != expected[i].name || h.fields[i].second != expected[i].descr)
      throw DatasetError(Reason::kLayoutMismatch, file,
                         "field " + std::to_string(i) + " is ('" + h.fields[i].first + "', '" +
                             h.fields[i].second + "'), expected ('" + expected[i].name + "', '" +
                             expected[i].descr + "')");
  }
}

}  // namespace roachlab::data::detail
