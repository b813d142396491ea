// Trial keys, comparison and names of the record's enums.
#include "host/dataset/trial_record.hpp"

#include <cstdio>
#include <cstring>
#include <type_traits>

#include "host/dataset/trial_fields.hpp"

namespace gk::host::dataset {
namespace {

constexpr std::uint64_t kFnvOffset = 14695981039346656037ull;
constexpr std::uint64_t kFnvPrime = 1099511628211ull;

void fnv_byte(std::uint64_t& h, std::uint8_t b) {
  h ^= b;
  h *= kFnvPrime;
}

void fnv_le(std::uint64_t& h, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) fnv_byte(h, static_cast<std::uint8_t>(v >> (8 * i)));
}

// Equality of one field; numbers and arrays of numbers bitwise (NaN equals the same NaN, 0.0 differs
// from -0.0). No field type has padding.
template <class T>
bool bitwise_equal(const T& a, const T& b) {
  if constexpr (std::is_same_v<T, std::string>) {
    return a == b;
  } else {
    return std::memcmp(&a, &b, sizeof(T)) == 0;
  }
}

}  // namespace

std::uint64_t trial_key(const std::string& object_id, Effector effector, HypothesisSource source,
                        std::uint64_t seed, std::uint32_t index) {
  std::uint64_t h = kFnvOffset;
  for (const char c : object_id) fnv_byte(h, static_cast<std::uint8_t>(c));
  fnv_byte(h, 0);
  fnv_byte(h, static_cast<std::uint8_t>(effector));
  fnv_byte(h, static_cast<std::uint8_t>(source));
  fnv_le(h, seed, 8);
  fnv_le(h, index, 4);
  return h;
}

std::string first_difference(const TrialRecord& a, const TrialRecord& b) {
  std::string found;
  visit_trial_fields([&](const char* name, auto get) {
    if (found.empty() && !bitwise_equal(get(a), get(b))) found = name;
  });
  if (!found.empty()) return found;
  if (a.contacts.size() != b.contacts.size()) return "contacts";
  for (std::size_t i = 0; i < a.contacts.size() && found.empty(); ++i) {
    visit_contact_fields([&](const char* name, auto get) {
      if (found.empty() && !bitwise_equal(get(a.contacts[i]), get(b.contacts[i])))
        found = std::string("contacts/") + name;
    });
  }
  return found;
}

bool same_trial(const TrialRecord& a, const TrialRecord& b) {
  return first_difference(a, b).empty();
}

std::string describe_trial(const TrialRecord& r) {
  char key[32];
  std::snprintf(key, sizeof key, "%016llx", static_cast<unsigned long long>(r.key));
  return r.object_id + "/" + to_string(r.source) + "/" + std::to_string(r.seed) + "/" +
         std::to_string(r.index) + " (key 0x" + key + ")";
}

const char* to_string(Effector e) {
  switch (e) {
    case Effector::kGripper:
      return "gripper";
    case Effector::kHand:
      return "hand";
  }
  return "unknown";
}

const char* to_string(HypothesisSource s) {
  switch (s) {
    case HypothesisSource::kBox:
      return "box";
    case HypothesisSource::kRandom:
      return "random";
    case HypothesisSource::kPerturb:
      return "perturb";
    case HypothesisSource::kEdgeContour:
      return "edge_contour";
    case HypothesisSource::kStrategy2d:
      return "strategy_2d";
  }
  return "unknown";
}

}  // namespace gk::host::dataset
