#include "firmware/runtime/config/config_loader.hpp"

#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <string>

#include <nlohmann/json.hpp>

namespace gk::fw {
namespace {

using Json = nlohmann::json;

void copy_to(std::array<char, 96>& dst, std::string_view s) {
  const std::size_t n = s.size() < dst.size() - 1 ? s.size() : dst.size() - 1;
  std::memcpy(dst.data(), s.data(), n);
  dst[n] = '\0';
}

__attribute__((format(printf, 2, 3))) LoadResult fail(std::string_view field, const char* fmt, ...) {
  LoadResult r;
  copy_to(r.field, field);
  char reason[256];
  std::va_list args;
  va_start(args, fmt);
  std::vsnprintf(reason, sizeof reason, fmt, args);
  va_end(args);
  if (field.empty()) {
    std::snprintf(r.message.data(), r.message.size(), "%s", reason);
  } else {
    std::snprintf(r.message.data(), r.message.size(), "%.*s: %s", static_cast<int>(field.size()),
                  field.data(), reason);
  }
  return r;
}

const char* json_type(const Json& j) {
  return j.type_name();
}

struct Walker {
  Params& params;
  LoadResult result;
  bool failed = false;

  void leaf(const char* path, const Json& value) {
    const ParamDesc* d = find_param(path);
    if (!d) {
      result = fail(path, "unknown parameter");
      failed = true;
      return;
    }
    auto set = [&](std::size_t i, const Json& v) {
      double x = 0.0;
      if (d->type == ParamType::kBool) {
        if (!v.is_boolean()) {
          result = fail(path, "expected a boolean, got %s", json_type(v));
          return false;
        }
        x = v.get<bool>() ? 1.0 : 0.0;
      } else {
        if (!v.is_number()) {
          result = fail(path, "expected a number, got %s", json_type(v));
          return false;
        }
        x = v.get<double>();
      }
      ParamError e;
      if (set_param(params, *d, i, x, &e) != Status::kOk) {
        char idx[24] = "";
        if (e.index >= 0) std::snprintf(idx, sizeof idx, "[%d] ", e.index);
        result = fail(path, "%s%g: %s", idx, x, e.reason);
        return false;
      }
      return true;
    };
    if (d->type == ParamType::kHex) {
      hex(path, *d, value);
      return;
    }
    if (d->count > 1) {
      if (!value.is_array()) {
        result = fail(path, "expected an array, got %s", json_type(value));
        failed = true;
        return;
      }
      if (value.size() != d->count) {
        result = fail(path, "expected an array of %u numbers, got %zu", static_cast<unsigned>(d->count),
                      value.size());
        failed = true;
        return;
      }
      for (std::size_t i = 0; i < d->count; ++i) {
        if (!set(i, value[i])) {
          failed = true;
          return;
        }
      }
      return;
    }
    if (!set(0, value)) failed = true;
  }

  // A kHex parameter: one string of exactly 2 x count hex digits, byte 0 first.
  void hex(const char* path, const ParamDesc& d, const Json& value) {
    if (!value.is_string()) {
      result = fail(path, "expected a string of %u hex digits, got %s", 2u * d.count, json_type(value));
      failed = true;
      return;
    }
    // Configure-time loader: the string is nlohmann's, not a firmware container.
    const auto& text = value.get_ref<const std::string&>();  // gk-allow(container): configure-time
    auto digit = [](char c) {
      return (c >= '0' && c <= '9')   ? c - '0'
             : (c >= 'a' && c <= 'f') ? c - 'a' + 10
             : (c >= 'A' && c <= 'F') ? c - 'A' + 10
                                      : -1;
    };
    // The text is not echoed: it may be most of a key.
    if (text.size() != 2u * d.count) {
      result = fail(path, "expected exactly %u hex digits, got %zu characters", 2u * d.count, text.size());
      failed = true;
      return;
    }
    for (std::size_t i = 0; i < text.size(); ++i) {
      if (digit(text[i]) < 0) {
        result = fail(path, "character %zu is not a hex digit (0-9, a-f, A-F)", i + 1);
        failed = true;
        return;
      }
    }
    for (std::size_t i = 0; i < d.count; ++i) {
      const double byte = static_cast<double>(digit(text[2 * i]) * 16 + digit(text[2 * i + 1]));
      ParamError e;
      if (set_param(params, d, i, byte, &e) != Status::kOk) {
        result = fail(path, "%s", e.reason);
        failed = true;
        return;
      }
    }
  }

  void object(const char* prefix, const Json& obj) {
    for (auto it = obj.begin(); it != obj.end() && !failed; ++it) {
      const auto& key = it.key();
      if (!key.empty() && key[0] == '_') continue;
      char path[96];
      if (prefix[0] == '\0') {
        std::snprintf(path, sizeof path, "%s", key.c_str());
      } else {
        std::snprintf(path, sizeof path, "%s.%s", prefix, key.c_str());
      }
      if (it.value().is_object()) {
        object(path, it.value());
      } else {
        leaf(path, it.value());
      }
    }
  }
};

LoadResult apply_document(const Json& doc, Params& params) {
  if (!doc.is_object()) return fail("", "top level is %s, expected an object", json_type(doc));
  Params work = params;
  Walker w{work, {}, false};
  w.object("", doc);
  if (w.failed) return w.result;
  const ParamError e = validate(work);
  if (!e.ok()) {
    const ParamDesc* d = find_param(e.field);
    char idx[24] = "";
    if (e.index >= 0) std::snprintf(idx, sizeof idx, "[%d] ", e.index);
    char range[96] = "";
    if (d) std::snprintf(range, sizeof range, " (allowed %g..%g %s)", d->min, d->max, d->unit);
    LoadResult r = fail(e.field, "%s%g: %s", idx, e.value, e.reason);
    if (d && (std::strcmp(e.reason, "below minimum") == 0 || std::strcmp(e.reason, "above maximum") == 0)) {
      const std::size_t used = std::strlen(r.message.data());
      std::snprintf(r.message.data() + used, r.message.size() - used, "%s", range);
    }
    return r;
  }
  params = work;
  LoadResult ok;
  ok.ok = true;
  return ok;
}

}  // namespace

LoadResult load_params_json(std::string_view json_text, Params& params) {
  Json doc;
  try {  // gk-allow(exception): configure-time loader, nlohmann reports the parse position by exception
    doc = Json::parse(json_text.begin(), json_text.end());
  } catch (const Json::parse_error& e) {  // gk-allow(exception): see above
    return fail("", "invalid JSON: %s", e.what());
  }
  return apply_document(doc, params);
}

LoadResult load_params_file(const char* path, Params& params) {
  std::FILE* f = std::fopen(path, "rb");  // gk-allow(io): configure-time file read, not firmware
  if (!f) return fail("", "cannot open parameter file %s", path);
  Json doc;
  bool parsed = false;
  char what[256] = "";
  try {  // gk-allow(exception): configure-time loader
    doc = Json::parse(f);
    parsed = true;
  } catch (const Json::parse_error& e) {  // gk-allow(exception): configure-time loader
    std::snprintf(what, sizeof what, "%s", e.what());
  }
  std::fclose(f);
  if (!parsed) return fail("", "%s: invalid JSON: %s", path, what);
  return apply_document(doc, params);
}

}  // namespace gk::fw
