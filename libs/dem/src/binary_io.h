// Little-endian binary records for checkpoints: trivially copyable values as their bytes,
// vectors as a u64 count and their elements.
#ifndef BLENDSIM_DEM_SRC_BINARY_IO_H_
#define BLENDSIM_DEM_SRC_BINARY_IO_H_

#include <algorithm>
#include <cstdint>
#include <istream>
#include <ostream>
#include <string>
#include <type_traits>
#include <vector>

namespace blendsim::dem::internal {

class BinaryWriter {
 public:
  explicit BinaryWriter(std::ostream& out) : out_(out) {}
  template <typename T>
  void Pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_.write(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <typename T>
  void Vector(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    Pod(static_cast<uint64_t>(v.size()));
    out_.write(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  void String(const std::string& s) {
    Pod(static_cast<uint64_t>(s.size()));
    out_.write(s.data(), static_cast<std::streamsize>(s.size()));
  }
  bool ok() const { return static_cast<bool>(out_); }

 private:
  std::ostream& out_;
};

class BinaryReader {
 public:
  explicit BinaryReader(std::istream& in) : in_(in) {}
  template <typename T>
  bool Pod(T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    in_.read(reinterpret_cast<char*>(&v), sizeof(T));
    return static_cast<bool>(in_);
  }
  // At most max_count elements. The elements are read a block (~1 MiB) at a time, so that a
  // corrupt count fails at the end of the data instead of allocating what it claims.
  template <typename T>
  bool Vector(std::vector<T>& v, uint64_t max_count = uint64_t(1) << 34) {
    static_assert(std::is_trivially_copyable_v<T>);
    uint64_t n;
    if (!Pod(n) || n > max_count) return false;
    v.clear();
    while (v.size() < n) {
      const std::size_t at = v.size();
      v.resize(at + static_cast<std::size_t>(std::min<uint64_t>(kBlockElements<T>, n - at)));
      in_.read(reinterpret_cast<char*>(v.data() + at),
               static_cast<std::streamsize>((v.size() - at) * sizeof(T)));
      if (!in_) return false;
    }
    return true;
  }
  bool String(std::string& s, uint64_t max_size) {
    uint64_t n;
    if (!Pod(n) || n > max_size) return false;
    s.clear();
    while (s.size() < n) {
      const std::size_t at = s.size();
      s.resize(at + static_cast<std::size_t>(std::min<uint64_t>(kBlockElements<char>, n - at)));
      in_.read(s.data() + at, static_cast<std::streamsize>(s.size() - at));
      if (!in_) return false;
    }
    return true;
  }

 private:
  template <typename T>
  static constexpr uint64_t kBlockElements = ((uint64_t(1) << 20) + sizeof(T) - 1) / sizeof(T);
  std::istream& in_;
};

}  // namespace blendsim::dem::internal

#endif  // BLENDSIM_DEM_SRC_BINARY_IO_H_
