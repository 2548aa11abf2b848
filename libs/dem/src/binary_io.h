// Little-endian binary records for checkpoints: trivially copyable values as their bytes,
// vectors as a u64 count and their elements.
#ifndef BLENDSIM_DEM_SRC_BINARY_IO_H_
#define BLENDSIM_DEM_SRC_BINARY_IO_H_

#include <algorithm>
#include <cstdint>
#include <istream>
#include <limits>
#include <ostream>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace blendsim::dem::internal {

class BinaryWriter {
 public:
  // Writes nothing and counts the bytes it would write (the length of a record before it).
  BinaryWriter() = default;
  explicit BinaryWriter(std::ostream& out) : out_(&out) {}
  template <typename T>
  void Pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    Bytes(&v, sizeof(T));
  }
  template <typename T>
  void Vector(std::span<const T> v) {
    static_assert(std::is_trivially_copyable_v<T>);
    Pod(static_cast<uint64_t>(v.size()));
    Bytes(v.data(), v.size_bytes());
  }
  template <typename T>
  void Vector(const std::vector<T>& v) {
    Vector(std::span<const T>(v));
  }
  void String(std::string_view s) {
    Pod(static_cast<uint64_t>(s.size()));
    Bytes(s.data(), s.size());
  }
  uint64_t bytes() const { return bytes_; }  // written (or counted) so far
  bool ok() const { return out_ == nullptr || static_cast<bool>(*out_); }

 private:
  void Bytes(const void* data, std::size_t n) {
    bytes_ += n;
    if (out_ != nullptr) {
      out_->write(static_cast<const char*>(data), static_cast<std::streamsize>(n));
    }
  }
  std::ostream* out_ = nullptr;
  uint64_t bytes_ = 0;
};

class BinaryReader {
 public:
  // Reads at most `limit` bytes from `in`: a read that would go beyond fails.
  explicit BinaryReader(std::istream& in, uint64_t limit = std::numeric_limits<uint64_t>::max())
      : in_(in), left_(limit) {}
  template <typename T>
  bool Pod(T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    return Bytes(&v, sizeof(T));
  }
  // At most max_count elements. The elements are read a block (~1 MiB) at a time, so that a
  // corrupt count fails at the end of the data instead of allocating what it claims; the
  // capacity grows geometrically up to the count, and a vector read whole holds no more.
  template <typename T>
  bool Vector(std::vector<T>& v, uint64_t max_count = uint64_t(1) << 34) {
    static_assert(std::is_trivially_copyable_v<T>);
    uint64_t n;
    if (!Pod(n) || n > max_count || n > left_ / sizeof(T)) return false;
    v.clear();
    return ReadBlocks(v, static_cast<std::size_t>(n));
  }
  bool String(std::string& s, uint64_t max_size) {
    uint64_t n;
    if (!Pod(n) || n > max_size || n > left_) return false;
    s.clear();
    return ReadBlocks(s, static_cast<std::size_t>(n));
  }
  // Passes over n bytes without keeping them.
  bool Skip(uint64_t n) {
    if (n > left_) return false;
    while (n > 0) {
      const auto block = static_cast<std::streamsize>(std::min<uint64_t>(n, uint64_t(1) << 20));
      in_.ignore(block);
      if (in_.gcount() != block) return false;
      n -= static_cast<uint64_t>(block);
      left_ -= static_cast<uint64_t>(block);
    }
    return true;
  }
  uint64_t left() const { return left_; }  // of the limit

 private:
  template <typename T>
  static constexpr uint64_t kBlockElements = ((uint64_t(1) << 20) + sizeof(T) - 1) / sizeof(T);
  template <typename Container>
  bool ReadBlocks(Container& v, std::size_t n) {
    using T = typename Container::value_type;
    while (v.size() < n) {
      const std::size_t at = v.size();
      const std::size_t next = at + std::min<std::size_t>(kBlockElements<T>, n - at);
      if (next > v.capacity()) v.reserve(std::min(n, std::max(next, 2 * v.capacity())));
      v.resize(next);
      if (!Bytes(v.data() + at, (next - at) * sizeof(T))) return false;
    }
    return true;
  }
  bool Bytes(void* data, std::size_t n) {
    if (n > left_) return false;
    in_.read(static_cast<char*>(data), static_cast<std::streamsize>(n));
    left_ -= n;
    return static_cast<bool>(in_);
  }
  std::istream& in_;
  uint64_t left_;
};

}  // namespace blendsim::dem::internal

#endif  // BLENDSIM_DEM_SRC_BINARY_IO_H_
