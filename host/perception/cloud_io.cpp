// PCD, PLY and XYZ readers. Every count read from a header is checked against the bytes present
// before anything is allocated, so arbitrary input cannot make the reader allocate without bound.
#include "host/perception/cloud_io.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>
#include <vector>

#include "host/perception/mesh_sampling.hpp"

namespace gk::host {
namespace {

constexpr std::size_t kMinPoints = 2;

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string extension_of(const std::string& path) {
  return lower(std::filesystem::path(path).extension().string());
}

// Splits a header line into whitespace-separated words.
std::vector<std::string_view> words(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    const std::size_t start = i;
    while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

bool parse_double(std::string_view s, double& out) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  if (ec == std::errc::result_out_of_range) {
    // Overflow keeps the sign as an infinity (dropped later as non-finite); underflow gives 0.
    const auto epos = s.find_first_of("eE");
    const bool big = epos == std::string_view::npos || s.find('-', epos) == std::string_view::npos;
    out = big ? (s.front() == '-' ? -HUGE_VAL : HUGE_VAL) : 0.0;
    return ptr == s.data() + s.size();
  }
  return ec == std::errc() && ptr == s.data() + s.size();
}

bool parse_size(std::string_view s, std::size_t& out) {
  if (s.empty()) return false;
  unsigned long long v = 0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || ptr != s.data() + s.size()) return false;
  out = static_cast<std::size_t>(v);
  return true;
}

// Cursor over the text body: yields whitespace-separated tokens and tracks lines.
class TextCursor {
 public:
  explicit TextCursor(std::string_view text) : text_(text) {}
  // Next token on the current line, or empty at end of line / data.
  bool next_line() {
    while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
    if (pos_ >= text_.size()) return false;
    ++pos_;
    ++line_;
    return pos_ < text_.size();
  }
  std::string_view token() {
    while (pos_ < text_.size() &&
           (text_[pos_] == ' ' || text_[pos_] == '\t' || text_[pos_] == '\r' || text_[pos_] == '\n')) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
    const std::size_t start = pos_;
    while (pos_ < text_.size() && !std::isspace(static_cast<unsigned char>(text_[pos_]))) ++pos_;
    return text_.substr(start, pos_ - start);
  }
  std::size_t line() const { return line_; }
  void set_line(std::size_t l) { line_ = l; }

 private:
  std::string_view text_;
  std::size_t pos_ = 0;
  std::size_t line_ = 1;
};

// Coordinates beyond this (m) are refused: no workspace is that large, and box extents would overflow.
constexpr double kMaxCoordinate = 1e6;

// Collects points, dropping non-finite ones (the first is remembered) and refusing huge ones.
struct PointSink {
  PointSink(std::string file, std::string what) : file_name(std::move(file)), label(std::move(what)) {}
  std::string file_name;  // for errors
  std::string label;      // "PLY vertex", "PCD point", "XYZ line"
  std::vector<double> xyz;
  std::size_t total = 0;
  std::size_t dropped = 0;
  std::string first_dropped;  // e.g. "XYZ line 4"

  // `where` is the 1-based line (XYZ) or point number; 0 = the running point count.
  void add(double x, double y, double z, std::size_t where = 0) {
    ++total;
    const auto at = [&] { return label + " " + std::to_string(where != 0 ? where : total); };
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
      if (dropped++ == 0) first_dropped = at();
      return;
    }
    if (std::fabs(x) > kMaxCoordinate || std::fabs(y) > kMaxCoordinate || std::fabs(z) > kMaxCoordinate) {
      throw InputError(file_name, at() + ": coordinate beyond +-1e6 m");
    }
    xyz.push_back(x);
    xyz.push_back(y);
    xyz.push_back(z);
  }

  PointCloud finish(const std::string& name) const {
    if (total == 0) throw InputError(name, "no points");
    const std::size_t n = xyz.size() / 3;
    if (n == 0) throw InputError(name, "all " + std::to_string(total) + " points are non-finite (NaN/Inf)");
    if (n < kMinPoints) {
      throw InputError(name, "only " + std::to_string(n) + " finite point (need at least " +
                                 std::to_string(kMinPoints) + ")");
    }
    PointCloud cloud(3, static_cast<Eigen::Index>(n));
    std::memcpy(cloud.data(), xyz.data(), xyz.size() * sizeof(double));
    return cloud;
  }
};

// Scalar types shared by PLY and PCD.
enum class Scalar { I8, U8, I16, U16, I32, U32, F32, F64 };

std::size_t scalar_size(Scalar s) {
  switch (s) {
    case Scalar::I8:
    case Scalar::U8:
      return 1;
    case Scalar::I16:
    case Scalar::U16:
      return 2;
    case Scalar::I32:
    case Scalar::U32:
    case Scalar::F32:
      return 4;
    case Scalar::F64:
      return 8;
  }
  return 1;
}

template <typename T>
T load(const unsigned char* p, bool big_endian) {
  std::array<unsigned char, sizeof(T)> b{};
  std::memcpy(b.data(), p, sizeof(T));
  if (big_endian != (std::endian::native == std::endian::big)) std::reverse(b.begin(), b.end());
  T v;
  std::memcpy(&v, b.data(), sizeof(T));
  return v;
}

double load_scalar(const unsigned char* p, Scalar s, bool big_endian) {
  switch (s) {
    case Scalar::I8:
      return static_cast<double>(load<std::int8_t>(p, big_endian));
    case Scalar::U8:
      return static_cast<double>(load<std::uint8_t>(p, big_endian));
    case Scalar::I16:
      return static_cast<double>(load<std::int16_t>(p, big_endian));
    case Scalar::U16:
      return static_cast<double>(load<std::uint16_t>(p, big_endian));
    case Scalar::I32:
      return static_cast<double>(load<std::int32_t>(p, big_endian));
    case Scalar::U32:
      return static_cast<double>(load<std::uint32_t>(p, big_endian));
    case Scalar::F32:
      return static_cast<double>(load<float>(p, big_endian));
    case Scalar::F64:
      return load<double>(p, big_endian);
  }
  return 0.0;
}

// Splits the header (up to and including the terminating line) from the body.
// Returns the header lines; `body_offset` is where data starts.
std::vector<std::string_view> header_lines(std::string_view bytes, std::string_view terminator_prefix,
                                           bool terminator_is_data_line, std::size_t& body_offset,
                                           const std::string& name, const char* what) {
  std::vector<std::string_view> lines;
  std::size_t pos = 0;
  constexpr std::size_t kMaxHeaderLines = 10000;
  while (pos < bytes.size()) {
    std::size_t end = bytes.find('\n', pos);
    const bool last = end == std::string_view::npos;
    if (last) end = bytes.size();
    std::string_view line = bytes.substr(pos, end - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos = last ? bytes.size() : end + 1;
    lines.push_back(line);
    if (lines.size() > kMaxHeaderLines) throw InputError(name, std::string(what) + " header too long");
    const auto w = words(line);
    if (!w.empty() && lower(std::string(w[0])) == terminator_prefix) {
      (void)terminator_is_data_line;
      body_offset = pos;
      return lines;
    }
  }
  std::string shown(terminator_prefix);
  if (std::string_view(what) == "PCD")
    std::transform(shown.begin(), shown.end(), shown.begin(),
                   [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  throw InputError(name, std::string(what) + " header has no '" + shown + "' line");
}

// ---------------------------------------------------------------------------------------------- PLY

struct PlyProperty {
  std::string name;
  Scalar type = Scalar::F32;
  bool is_list = false;
  Scalar count_type = Scalar::U8;
};

struct PlyElement {
  std::string name;
  std::size_t count = 0;
  std::vector<PlyProperty> properties;
};

std::optional<Scalar> ply_scalar(std::string_view t) {
  const std::string s = lower(std::string(t));
  if (s == "char" || s == "int8") return Scalar::I8;
  if (s == "uchar" || s == "uint8") return Scalar::U8;
  if (s == "short" || s == "int16") return Scalar::I16;
  if (s == "ushort" || s == "uint16") return Scalar::U16;
  if (s == "int" || s == "int32") return Scalar::I32;
  if (s == "uint" || s == "uint32") return Scalar::U32;
  if (s == "float" || s == "float32") return Scalar::F32;
  if (s == "double" || s == "float64") return Scalar::F64;
  return std::nullopt;
}

// Face vertex indices must name a vertex: mesh importers index with them unchecked.
bool is_face_index(const PlyElement& e, const PlyProperty& p) {
  return e.name == "face" && p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index");
}
void check_face_size(double n, std::size_t face, const std::string& name) {
  if (n < 3) throw InputError(name, "PLY face " + std::to_string(face + 1) + " has fewer than 3 vertices");
}
void check_face_index(double v, std::size_t vertices, std::size_t face, const std::string& name) {
  if (!(v >= 0.0) || v >= static_cast<double>(vertices)) {
    char shown[32];
    std::snprintf(shown, sizeof shown, "%.0f", v);
    throw InputError(name, "PLY face " + std::to_string(face + 1) + ": vertex index " + shown +
                               " out of range (" + std::to_string(vertices) + " vertices)");
  }
}

CloudReadResult parse_ply(std::string_view bytes, const std::string& name) {
  if (bytes.size() < 3 || bytes.substr(0, 3) != "ply")
    throw InputError(name, "not a PLY file (missing 'ply' magic)");
  std::size_t body = 0;
  const auto lines = header_lines(bytes, "end_header", false, body, name, "PLY");
  enum class Fmt { Ascii, Le, Be } fmt = Fmt::Ascii;
  bool have_format = false;
  std::vector<PlyElement> elements;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const auto w = words(lines[i]);
    if (w.empty()) continue;
    const std::string key = lower(std::string(w[0]));
    const std::string where = "PLY header line " + std::to_string(i + 1) + ": ";
    if (key == "comment" || key == "obj_info" || key == "end_header") continue;
    if (key == "format") {
      if (w.size() < 2) throw InputError(name, where + "format without a value");
      const std::string f = lower(std::string(w[1]));
      if (f == "ascii")
        fmt = Fmt::Ascii;
      else if (f == "binary_little_endian")
        fmt = Fmt::Le;
      else if (f == "binary_big_endian")
        fmt = Fmt::Be;
      else
        throw InputError(name, where + "unknown format '" + std::string(w[1]) + "'");
      have_format = true;
    } else if (key == "element") {
      PlyElement e;
      if (w.size() < 3 || !parse_size(w[2], e.count)) throw InputError(name, where + "bad element line");
      e.name = lower(std::string(w[1]));
      elements.push_back(std::move(e));
    } else if (key == "property") {
      if (elements.empty()) throw InputError(name, where + "property before any element");
      PlyProperty p;
      if (w.size() >= 5 && lower(std::string(w[1])) == "list") {
        const auto ct = ply_scalar(w[2]);
        const auto it = ply_scalar(w[3]);
        if (!ct || !it || *ct == Scalar::F32 || *ct == Scalar::F64)
          throw InputError(name, where + "bad list property");
        p.is_list = true;
        p.count_type = *ct;
        p.type = *it;
        p.name = lower(std::string(w[4]));
      } else if (w.size() >= 3) {
        const auto t = ply_scalar(w[1]);
        if (!t) throw InputError(name, where + "unknown property type '" + std::string(w[1]) + "'");
        p.type = *t;
        p.name = lower(std::string(w[2]));
      } else {
        throw InputError(name, where + "bad property line");
      }
      elements.back().properties.push_back(std::move(p));
    } else {
      throw InputError(name, where + "unexpected keyword '" + std::string(w[0]) + "'");
    }
  }
  if (!have_format) throw InputError(name, "PLY header has no format line");
  const auto vit =
      std::find_if(elements.begin(), elements.end(), [](const PlyElement& e) { return e.name == "vertex"; });
  if (vit == elements.end()) throw InputError(name, "PLY has no vertex element");
  int ix = -1, iy = -1, iz = -1;
  for (std::size_t k = 0; k < vit->properties.size(); ++k) {
    const auto& p = vit->properties[k];
    if (p.is_list) continue;
    if (p.name == "x") ix = static_cast<int>(k);
    if (p.name == "y") iy = static_cast<int>(k);
    if (p.name == "z") iz = static_cast<int>(k);
  }
  if (ix < 0 || iy < 0 || iz < 0) throw InputError(name, "PLY vertex element lacks x, y or z properties");

  CloudReadResult result;
  for (const auto& e : elements) {
    if (e.name == "face") result.ply_faces = e.count;
  }
  const std::string_view data = bytes.substr(body);
  PointSink sink(name, "PLY vertex");
  if (fmt == Fmt::Ascii) {
    result.format = "ply ascii";
    // Each value takes at least two bytes ("0 "), so a count beyond that is a lie.
    TextCursor cur(data);
    for (const auto& e : elements) {
      // Each value takes at least one byte and a separator.
      if (e.count > 0 && e.count > (data.size() + 1) / 2 / std::max<std::size_t>(e.properties.size(), 1)) {
        throw InputError(name, "PLY element '" + e.name + "' declares more items than the data holds");
      }
      const bool is_vertex = &e == &*vit;
      if (is_vertex) sink.xyz.reserve(3 * e.count);
      std::vector<double> values(e.properties.size());
      for (std::size_t item = 0; item < e.count; ++item) {
        for (std::size_t k = 0; k < e.properties.size(); ++k) {
          const auto& p = e.properties[k];
          std::size_t n = 1;
          if (p.is_list) {
            const auto t = cur.token();
            double c = 0;
            if (t.empty() || !parse_double(t, c) || c < 0 || c > 1e6 || c != std::floor(c)) {
              throw InputError(name, "PLY ascii data: bad list count in element '" + e.name + "'");
            }
            n = static_cast<std::size_t>(c);
            if (is_face_index(e, p)) check_face_size(c, item, name);
          }
          for (std::size_t j = 0; j < n; ++j) {
            const auto t = cur.token();
            if (t.empty()) throw InputError(name, "PLY ascii data ends early in element '" + e.name + "'");
            double v = 0;
            if (!parse_double(t, v)) {
              throw InputError(name, "PLY ascii data: bad number '" + std::string(t.substr(0, 32)) + "'");
            }
            if (!p.is_list) values[k] = v;
            if (p.is_list && is_face_index(e, p)) check_face_index(v, vit->count, item, name);
          }
        }
        if (is_vertex) {
          sink.add(values[static_cast<std::size_t>(ix)], values[static_cast<std::size_t>(iy)],
                   values[static_cast<std::size_t>(iz)]);
        }
      }
    }
  } else {
    const bool be = fmt == Fmt::Be;
    result.format = be ? "ply binary_big_endian" : "ply binary_little_endian";
    const auto* p = reinterpret_cast<const unsigned char*>(data.data());
    std::size_t off = 0;
    const std::size_t size = data.size();
    for (const auto& e : elements) {
      const bool is_vertex = &e == &*vit;
      bool fixed = true;
      std::size_t stride = 0;
      std::vector<std::size_t> offsets;
      for (const auto& prop : e.properties) {
        offsets.push_back(stride);
        if (prop.is_list) fixed = false;
        stride += prop.is_list ? scalar_size(prop.count_type) : scalar_size(prop.type);
      }
      // `stride` is a lower bound of the bytes per item; check before allocating or looping.
      if (stride == 0 && e.count > 0) {
        if (is_vertex) throw InputError(name, "PLY vertex element has no properties");
        continue;
      }
      if (e.count > (size - off) / std::max<std::size_t>(stride, 1)) {
        throw InputError(name, "PLY binary data truncated in element '" + e.name + "' (" +
                                   std::to_string(e.count) + " declared)");
      }
      if (is_vertex) sink.xyz.reserve(3 * e.count);
      if (fixed) {
        if (is_vertex) {
          const auto& px = e.properties[static_cast<std::size_t>(ix)];
          const auto& py = e.properties[static_cast<std::size_t>(iy)];
          const auto& pz = e.properties[static_cast<std::size_t>(iz)];
          for (std::size_t item = 0; item < e.count; ++item) {
            const unsigned char* q = p + off + item * stride;
            sink.add(load_scalar(q + offsets[static_cast<std::size_t>(ix)], px.type, be),
                     load_scalar(q + offsets[static_cast<std::size_t>(iy)], py.type, be),
                     load_scalar(q + offsets[static_cast<std::size_t>(iz)], pz.type, be));
          }
        }
        off += e.count * stride;
      } else {
        std::array<double, 3> xyz{};
        for (std::size_t item = 0; item < e.count; ++item) {
          for (std::size_t k = 0; k < e.properties.size(); ++k) {
            const auto& prop = e.properties[k];
            if (prop.is_list) {
              const std::size_t cs = scalar_size(prop.count_type);
              if (size - off < cs)
                throw InputError(name, "PLY binary data truncated in element '" + e.name + "'");
              const double c = load_scalar(p + off, prop.count_type, be);
              off += cs;
              if (c < 0) throw InputError(name, "PLY binary data: negative list count in '" + e.name + "'");
              const std::size_t bytes_needed = static_cast<std::size_t>(c) * scalar_size(prop.type);
              if (size - off < bytes_needed) {
                throw InputError(name, "PLY binary data truncated in element '" + e.name + "'");
              }
              if (is_face_index(e, prop)) {
                check_face_size(c, item, name);
                for (std::size_t j = 0; j < static_cast<std::size_t>(c); ++j) {
                  check_face_index(load_scalar(p + off + j * scalar_size(prop.type), prop.type, be),
                                   vit->count, item, name);
                }
              }
              off += bytes_needed;
            } else {
              const std::size_t s = scalar_size(prop.type);
              if (size - off < s)
                throw InputError(name, "PLY binary data truncated in element '" + e.name + "'");
              const double v = load_scalar(p + off, prop.type, be);
              off += s;
              if (static_cast<int>(k) == ix) xyz[0] = v;
              if (static_cast<int>(k) == iy) xyz[1] = v;
              if (static_cast<int>(k) == iz) xyz[2] = v;
            }
          }
          if (is_vertex) sink.add(xyz[0], xyz[1], xyz[2]);
        }
      }
    }
  }
  result.points = sink.finish(name);
  result.dropped_non_finite = sink.dropped;
  result.first_non_finite = sink.first_dropped;
  return result;
}

// ---------------------------------------------------------------------------------------------- PCD

CloudReadResult parse_pcd(std::string_view bytes, const std::string& name) {
  std::size_t body = 0;
  const auto lines = header_lines(bytes, "data", true, body, name, "PCD");
  std::vector<std::string> fields;
  std::vector<std::size_t> sizes;
  std::vector<char> types;
  std::vector<std::size_t> counts;
  std::size_t width = 0, height = 1, points = 0;
  bool have_points = false, have_width = false;
  std::string data_kind;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const auto w = words(lines[i]);
    if (w.empty() || w[0].front() == '#') continue;
    const std::string key = lower(std::string(w[0]));
    const std::string where = "PCD header line " + std::to_string(i + 1) + ": ";
    if (key == "version" || key == "viewpoint") continue;
    if (key == "fields" || key == "columns") {
      for (std::size_t k = 1; k < w.size(); ++k) fields.push_back(lower(std::string(w[k])));
    } else if (key == "size") {
      for (std::size_t k = 1; k < w.size(); ++k) {
        std::size_t s = 0;
        if (!parse_size(w[k], s) || (s != 1 && s != 2 && s != 4 && s != 8))
          throw InputError(name, where + "bad SIZE");
        sizes.push_back(s);
      }
    } else if (key == "type") {
      for (std::size_t k = 1; k < w.size(); ++k) {
        const char t = static_cast<char>(std::toupper(static_cast<unsigned char>(w[k].front())));
        if (w[k].size() != 1 || (t != 'F' && t != 'I' && t != 'U'))
          throw InputError(name, where + "bad TYPE");
        types.push_back(t);
      }
    } else if (key == "count") {
      for (std::size_t k = 1; k < w.size(); ++k) {
        std::size_t c = 0;
        if (!parse_size(w[k], c) || c == 0 || c > 1000000) throw InputError(name, where + "bad COUNT");
        counts.push_back(c);
      }
    } else if (key == "width") {
      if (w.size() < 2 || !parse_size(w[1], width)) throw InputError(name, where + "bad WIDTH");
      have_width = true;
    } else if (key == "height") {
      if (w.size() < 2 || !parse_size(w[1], height)) throw InputError(name, where + "bad HEIGHT");
    } else if (key == "points") {
      if (w.size() < 2 || !parse_size(w[1], points)) throw InputError(name, where + "bad POINTS");
      have_points = true;
    } else if (key == "data") {
      if (w.size() < 2) throw InputError(name, where + "DATA without a kind");
      data_kind = lower(std::string(w[1]));
    } else {
      throw InputError(name, where + "unexpected keyword '" + std::string(w[0]) + "'");
    }
  }
  if (fields.empty()) throw InputError(name, "PCD header has no FIELDS");
  if (counts.empty()) counts.assign(fields.size(), 1);
  if (sizes.size() != fields.size() || types.size() != fields.size() || counts.size() != fields.size()) {
    throw InputError(name, "PCD header: FIELDS, SIZE, TYPE and COUNT disagree in length");
  }
  if (!have_points) {
    if (!have_width) throw InputError(name, "PCD header has neither POINTS nor WIDTH");
    if (height != 0 && width > SIZE_MAX / height)
      throw InputError(name, "PCD header: WIDTH*HEIGHT overflows");
    points = width * height;
  }
  std::array<int, 3> field_of{-1, -1, -1};
  for (std::size_t k = 0; k < fields.size(); ++k) {
    for (int a = 0; a < 3; ++a) {
      if (fields[k] == std::string(1, "xyz"[a])) field_of[static_cast<std::size_t>(a)] = static_cast<int>(k);
    }
  }
  if (field_of[0] < 0 || field_of[1] < 0 || field_of[2] < 0)
    throw InputError(name, "PCD has no x, y and z fields");
  auto scalar_of = [&](std::size_t k) -> Scalar {
    const std::size_t s = sizes[k];
    const char t = types[k];
    if (t == 'F') {
      if (s == 4) return Scalar::F32;
      if (s == 8) return Scalar::F64;
      throw InputError(name, "PCD field '" + fields[k] + "': float of size " + std::to_string(s));
    }
    if (s == 8) throw InputError(name, "PCD field '" + fields[k] + "': 64-bit integers are not supported");
    if (t == 'I') return s == 1 ? Scalar::I8 : s == 2 ? Scalar::I16 : Scalar::I32;
    return s == 1 ? Scalar::U8 : s == 2 ? Scalar::U16 : Scalar::U32;
  };
  CloudReadResult result;
  PointSink sink(name, "PCD point");
  const std::string_view data = bytes.substr(body);
  if (data_kind == "ascii") {
    result.format = "pcd ascii";
    std::size_t values_per_point = 0;
    for (auto c : counts) values_per_point += c;
    if (points > (data.size() + 1) / 2 / values_per_point) {
      throw InputError(name, "PCD declares " + std::to_string(points) + " points, the data is shorter");
    }
    std::vector<double> v(values_per_point);
    std::array<std::size_t, 3> col{};
    for (int a = 0; a < 3; ++a) {
      std::size_t c = 0;
      for (int k = 0; k < field_of[static_cast<std::size_t>(a)]; ++k)
        c += counts[static_cast<std::size_t>(k)];
      col[static_cast<std::size_t>(a)] = c;
    }
    sink.xyz.reserve(3 * points);
    TextCursor cur(data);
    for (std::size_t i = 0; i < points; ++i) {
      for (std::size_t k = 0; k < values_per_point; ++k) {
        const auto t = cur.token();
        if (t.empty()) {
          throw InputError(name, "PCD ascii data ends after " + std::to_string(i) + " of " +
                                     std::to_string(points) + " points");
        }
        if (!parse_double(t, v[k])) {
          throw InputError(name, "PCD ascii data: bad number '" + std::string(t.substr(0, 32)) +
                                     "' at point " + std::to_string(i));
        }
      }
      sink.add(v[col[0]], v[col[1]], v[col[2]]);
    }
  } else if (data_kind == "binary") {
    result.format = "pcd binary";
    std::size_t stride = 0;
    std::array<std::size_t, 3> off{};
    for (std::size_t k = 0; k < fields.size(); ++k) {
      for (int a = 0; a < 3; ++a) {
        if (field_of[static_cast<std::size_t>(a)] == static_cast<int>(k))
          off[static_cast<std::size_t>(a)] = stride;
      }
      stride += sizes[k] * counts[k];
    }
    if (points > data.size() / stride) {
      throw InputError(name, "PCD binary data truncated (" + std::to_string(points) +
                                 " points declared, room for " + std::to_string(data.size() / stride) + ")");
    }
    std::array<Scalar, 3> st{};
    for (int a = 0; a < 3; ++a)
      st[static_cast<std::size_t>(a)] =
          scalar_of(static_cast<std::size_t>(field_of[static_cast<std::size_t>(a)]));
    sink.xyz.reserve(3 * points);
    const auto* p = reinterpret_cast<const unsigned char*>(data.data());
    for (std::size_t i = 0; i < points; ++i) {
      const unsigned char* q = p + i * stride;
      sink.add(load_scalar(q + off[0], st[0], false), load_scalar(q + off[1], st[1], false),
               load_scalar(q + off[2], st[2], false));
    }
  } else if (data_kind == "binary_compressed") {
    throw InputError(name, "PCD DATA binary_compressed is not supported (save as binary or ascii)");
  } else {
    throw InputError(name, "PCD DATA kind '" + data_kind + "' is unknown (expected ascii or binary)");
  }
  result.points = sink.finish(name);
  result.dropped_non_finite = sink.dropped;
  result.first_non_finite = sink.first_dropped;
  return result;
}

// ---------------------------------------------------------------------------------------------- XYZ

CloudReadResult parse_xyz(std::string_view bytes, const std::string& name) {
  CloudReadResult result;
  result.format = "xyz";
  PointSink sink(name, "XYZ line");
  std::size_t pos = 0;
  std::size_t line_no = 0;
  while (pos < bytes.size()) {
    std::size_t end = bytes.find('\n', pos);
    if (end == std::string_view::npos) end = bytes.size();
    std::string_view line = bytes.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    // Commas and semicolons separate like spaces.
    std::array<double, 3> v{};
    int n = 0;
    std::size_t i = 0;
    bool comment = false;
    while (i < line.size() && n < 3) {
      while (i < line.size() &&
             (std::isspace(static_cast<unsigned char>(line[i])) || line[i] == ',' || line[i] == ';'))
        ++i;
      if (i >= line.size()) break;
      if (line[i] == '#' || (n == 0 && line[i] == '/' && i + 1 < line.size() && line[i + 1] == '/')) {
        comment = true;
        break;
      }
      const std::size_t start = i;
      while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i])) && line[i] != ',' &&
             line[i] != ';')
        ++i;
      const std::string_view tok = line.substr(start, i - start);
      if (!parse_double(tok, v[static_cast<std::size_t>(n)])) {
        throw InputError(name, "XYZ line " + std::to_string(line_no) + ": bad number '" +
                                   std::string(tok.substr(0, 32)) + "'");
      }
      ++n;
    }
    if (n == 0) continue;  // blank or comment line
    if (n < 3) {
      throw InputError(name, "XYZ line " + std::to_string(line_no) + ": expected 3 coordinates, found " +
                                 std::to_string(n) + (comment ? " before a comment" : ""));
    }
    sink.add(v[0], v[1], v[2], line_no);  // further columns (normals, colours) are ignored
  }
  result.points = sink.finish(name);
  result.dropped_non_finite = sink.dropped;
  result.first_non_finite = sink.first_dropped;
  return result;
}

std::string read_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(path, "no such file");
  if (std::filesystem::is_directory(path, ec)) throw InputError(path, "is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open file");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(path, "read error");
  return std::move(ss).str();
}

bool is_mesh_extension(const std::string& ext) {
  return ext == ".obj" || ext == ".stl";
}

}  // namespace

std::optional<CloudFormat> cloud_format_from_path(const std::string& path) {
  const std::string ext = extension_of(path);
  if (ext == ".pcd") return CloudFormat::Pcd;
  if (ext == ".ply") return CloudFormat::Ply;
  if (ext == ".xyz" || ext == ".txt" || ext == ".pts" || ext == ".asc") return CloudFormat::Xyz;
  return std::nullopt;
}

CloudReadResult parse_point_cloud(std::string_view bytes, CloudFormat format, const std::string& name) {
  if (bytes.empty()) throw InputError(name, "empty file");
  switch (format) {
    case CloudFormat::Pcd:
      return parse_pcd(bytes, name);
    case CloudFormat::Ply:
      return parse_ply(bytes, name);
    case CloudFormat::Xyz:
      return parse_xyz(bytes, name);
  }
  throw InputError(name, "unknown format");
}

CloudReadResult read_point_cloud(const std::string& path) {
  const auto format = cloud_format_from_path(path);
  if (!format) {
    throw InputError(path,
                     "unknown point-cloud format '" + extension_of(path) + "' (expected .pcd, .ply or .xyz)");
  }
  const std::string bytes = read_file(path);
  return parse_point_cloud(bytes, *format, path);
}

namespace {
PointCloud sample_mesh(const std::string& path, const TriangleMesh& mesh, const LoadOptions& options) {
  try {
    return sample_surface(mesh, options.mesh_samples, options.seed);
  } catch (const std::invalid_argument& e) {
    throw InputError(path, "mesh has no surface area to sample");
  }
}
}  // namespace

LoadedCloud load_cloud(const std::string& path, const LoadOptions& options) {
  const std::string ext = extension_of(path);
  if (options.mesh_samples == 0 || options.mesh_samples > kMaxMeshSamples) {
    throw InputError(
        path, "mesh samples must be in 1..10000000 (got " + std::to_string(options.mesh_samples) + ")");
  }
  LoadedCloud out;
  if (is_mesh_extension(ext)) {
    const TriangleMesh mesh = read_mesh(path);
    out.points = sample_mesh(path, mesh, options);
    out.source = "mesh " + ext.substr(1) + " (" + std::to_string(mesh.triangles.cols()) + " triangles, " +
                 std::to_string(options.mesh_samples) + " samples)";
    return out;
  }
  const auto format = cloud_format_from_path(path);
  if (!format) {
    throw InputError(path, "unknown format '" + ext + "' (expected .pcd, .ply, .xyz, .obj or .stl)");
  }
  CloudReadResult r = read_point_cloud(path);
  if (*format == CloudFormat::Ply && r.ply_faces > 0 && options.sample_ply_meshes) {
    const TriangleMesh mesh = read_mesh(path);
    out.points = sample_mesh(path, mesh, options);
    out.source = "mesh ply (" + std::to_string(mesh.triangles.cols()) + " triangles, " +
                 std::to_string(options.mesh_samples) + " samples)";
    return out;
  }
  if (r.dropped_non_finite > 0 && !options.drop_non_finite) {
    throw InputError(path, r.first_non_finite + ": non-finite coordinate (NaN/Inf); " +
                               std::to_string(r.dropped_non_finite) + " such point(s) in the file");
  }
  out.points = std::move(r.points);
  out.dropped_non_finite = r.dropped_non_finite;
  out.source = r.format;
  return out;
}

}  // namespace gk::host
