#pragma once
// What a step carries from one step to the next, as named host arrays, for
// checkpoints: export after a forced rebuild of the lists, import into a
// fresh step (which rebuilds its lists from the imported poses the same way
// and takes the history back by key). Kernels know nothing of files: the
// caller stores the blocks (io/checkpoint.hpp).
//
// Values are copied bit for bit (no unit or frame conversion): angular
// velocity stays in the body frame, quaternions are not renormalised.
#include <kernels/contact_law.hpp>
#include <kernels/state.hpp>

#include <algorithm>

#include <cstdint>
#include <cstring>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace talus {

struct EngineState {
  std::map<std::string, std::vector<double>> reals;
  std::map<std::string, std::vector<std::int64_t>> integers;

  const std::vector<double>& real_block(const std::string& name) const {
    const auto it = reals.find(name);
    if (it == reals.end()) throw std::runtime_error("engine state has no block '" + name + "'");
    return it->second;
  }
  const std::vector<std::int64_t>& integer_block(const std::string& name) const {
    const auto it = integers.find(name);
    if (it == integers.end()) throw std::runtime_error("engine state has no block '" + name + "'");
    return it->second;
  }
};

// Touching pairs of the current pair list, on the host: grains i < j and the
// force on j from i (the sum over the pair's contacts).
struct PairForceRecord {
  int i = 0;
  int j = 0;
  double force[3] = {0, 0, 0};
};

namespace state_io {

// Is any bit of v set (a -0.0 counts: it is carried as it is)?
inline bool any_bit(const Vec3& v) {
  const Vec3 zero{0, 0, 0};
  return std::memcmp(&v, &zero, sizeof(Vec3)) != 0;
}

// The element types carried, as rows of numbers.
inline void put(std::vector<double>& out, const Vec3& v) { out.insert(out.end(), {v.x, v.y, v.z}); }
inline void put(std::vector<double>& out, const Quat& q) { out.insert(out.end(), {q.w, q.x, q.y, q.z}); }
inline void put(std::vector<double>& out, const ContactDissipation& d) {
  out.insert(out.end(), {d.damping, d.friction});
}
inline void put(std::vector<double>& out, const double v) { out.push_back(v); }
inline void get(const double* in, Vec3& v) { v = Vec3{in[0], in[1], in[2]}; }
inline void get(const double* in, double& v) { v = in[0]; }
inline void get(const double* in, Quat& q) { q = Quat{in[0], in[1], in[2], in[3]}; }
inline void get(const double* in, ContactDissipation& d) { d = ContactDissipation{in[0], in[1]}; }
template <class T>
constexpr std::size_t width() {
  return sizeof(T) / sizeof(double);  // double 1, Vec3 3, Quat 4, ContactDissipation 2: plain aggregates of doubles
}
static_assert(width<Vec3>() == 3 && width<Quat>() == 4 && width<ContactDissipation>() == 2,
              "carried element types are plain aggregates of doubles");
inline Vec3 vec3_at(const std::vector<double>& in, std::size_t k) { return {in[3 * k], in[3 * k + 1], in[3 * k + 2]}; }

inline void check_size(const std::vector<double>& v, std::size_t n, const std::string& name) {
  if (v.size() != n)
    throw std::runtime_error("engine state block '" + name + "' has " + std::to_string(v.size()) +
                             " values, this scene needs " + std::to_string(n));
}

// A 1-D view (per grain or slot) to and from a flat host array.
template <class View>
std::vector<double> export_rows(const View& view) {
  auto host = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), view);
  std::vector<double> out;
  for (std::size_t k = 0; k < host.extent(0); ++k) put(out, host(k));
  return out;
}
template <class View>
void import_rows(const View& view, const std::vector<double>& in, const std::string& name) {
  using T = typename View::non_const_value_type;
  check_size(in, width<T>() * view.extent(0), name);
  auto host = Kokkos::create_mirror_view(view);
  for (std::size_t k = 0; k < host.extent(0); ++k) get(in.data() + width<T>() * k, host(k));
  Kokkos::deep_copy(view, host);
}

// A 2-D view of Vec3 [a][b], row by row whatever the layout.
template <class View>
std::vector<double> export_vec3_table(const View& view) {
  auto host = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), view);
  std::vector<double> out;
  for (std::size_t a = 0; a < host.extent(0); ++a)
    for (std::size_t b = 0; b < host.extent(1); ++b) put(out, host(a, b));
  return out;
}
template <class View>
void import_vec3_table(const View& view, const std::vector<double>& in, const std::string& name) {
  check_size(in, 3 * view.extent(0) * view.extent(1), name);
  auto host = Kokkos::create_mirror_view(view);
  std::size_t k = 0;
  for (std::size_t a = 0; a < host.extent(0); ++a)
    for (std::size_t b = 0; b < host.extent(1); ++b) host(a, b) = vec3_at(in, k++);
  Kokkos::deep_copy(view, host);
}

// Keys of `width` integers each, flat and in ascending lexicographic order
// (the pair lists' order: first grain, second grain, feature pair id).
class SortedKeys {
 public:
  SortedKeys(const std::vector<std::int64_t>& keys, std::size_t width, const std::string& name)
      : keys_(keys), width_(width) {
    if (width == 0 || keys.size() % width != 0)
      throw std::runtime_error("engine state block '" + name + "' is not a list of keys of " + std::to_string(width));
    for (std::size_t k = 1; k < size(); ++k)
      if (!less(k - 1, keys_.data() + k * width_))
        throw std::runtime_error("engine state block '" + name + "' is not in ascending order");
  }
  std::size_t size() const { return keys_.size() / width_; }
  // Index of `key` (width integers), or -1.
  long find(const std::int64_t* key) const {
    std::size_t lo = 0, hi = size();
    while (lo < hi) {
      const std::size_t mid = (lo + hi) / 2;
      if (less(mid, key))
        lo = mid + 1;
      else
        hi = mid;
    }
    if (lo < size() && std::equal(key, key + width_, keys_.data() + lo * width_)) return static_cast<long>(lo);
    return -1;
  }

 private:
  bool less(std::size_t k, const std::int64_t* key) const {
    return std::lexicographical_compare(keys_.data() + k * width_, keys_.data() + (k + 1) * width_, key, key + width_);
  }
  const std::vector<std::int64_t>& keys_;
  std::size_t width_;
};

// Host copy of the first n entries of a 1-D view.
template <class View>
auto host_prefix(const View& view, int n) {
  return Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), Kokkos::subview(view, std::make_pair(0, n)));
}

}  // namespace state_io
}  // namespace talus
