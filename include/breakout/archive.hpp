// A binary archive of a run's state (checkpoint and restart, docs/checkpoint.md): one function,
// `archive(Ar&)`, lists a class's members once and serves both directions, so writing and
// reading cannot drift apart.
//
//   template <class Ar> void archive(Ar& ar) { ar(x_, v_, damage_, counters_); }
//
// Members are written as their bytes (arithmetic types, enums and trivially copyable structs),
// as a length and the bytes (std::vector of trivially copyable elements, std::string), or through
// their own archive(Ar&). The bytes are this machine's: a checkpoint is read back on the machine
// type that wrote it (the header of checkpoint.hpp records the byte order and the type sizes).
// A reader never reads past its end: a short or corrupt buffer sets failed() and zero-fills.
#pragma once
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

namespace breakout {

namespace archive_detail {
template <class T, class = void>
struct HasArchive : std::false_type {};
template <class T>
struct HasArchive<T, std::void_t<decltype(std::declval<T&>().archive(std::declval<int&>()))>> : std::true_type {};
template <class T>
struct IsVector : std::false_type {};
template <class T, class A>
struct IsVector<std::vector<T, A>> : std::true_type {};
}  // namespace archive_detail

class ArchiveWriter {
 public:
  static constexpr bool reading = false;
  template <class... T>
  void operator()(T&... values) {
    (one(values), ...);
  }
  const std::string& bytes() const { return out_; }
  std::string& bytes() { return out_; }

 private:
  void raw(const void* p, std::size_t n) { out_.append(static_cast<const char*>(p), n); }
  template <class T>
  void one(T& v) {
    if constexpr (std::is_same_v<T, std::string>) {
      const std::uint64_t n = v.size();
      raw(&n, sizeof n), raw(v.data(), v.size());
    } else if constexpr (archive_detail::IsVector<T>::value) {
      using E = typename T::value_type;
      static_assert(std::is_trivially_copyable_v<E>, "vectors are archived as their bytes");
      const std::uint64_t n = v.size();
      raw(&n, sizeof n), raw(v.data(), v.size() * sizeof(E));
    } else if constexpr (archive_detail::HasArchive<T>::value) {
      v.archive(*this);
    } else {
      static_assert(std::is_trivially_copyable_v<T>, "archive: give the class an archive(Ar&)");
      raw(&v, sizeof v);
    }
  }
  std::string out_;
};

class ArchiveReader {
 public:
  static constexpr bool reading = true;
  ArchiveReader(const char* data, std::size_t size) : p_(data), end_(data + size) {}
  template <class... T>
  void operator()(T&... values) {
    (one(values), ...);
  }
  bool failed() const { return failed_; }
  std::size_t left() const { return static_cast<std::size_t>(end_ - p_); }

 private:
  bool raw(void* dst, std::size_t n) {
    if (failed_ || n > left()) {
      failed_ = true, std::memset(dst, 0, n);
      return false;
    }
    std::memcpy(dst, p_, n), p_ += n;
    return true;
  }
  std::uint64_t count(std::size_t elementSize) {
    std::uint64_t n = 0;
    raw(&n, sizeof n);
    if (elementSize && n > left() / elementSize) failed_ = true, n = 0;  // longer than what is left: corrupt
    return failed_ ? 0 : n;
  }
  template <class T>
  void one(T& v) {
    if constexpr (std::is_same_v<T, std::string>) {
      v.resize(count(1));
      raw(v.data(), v.size());
    } else if constexpr (archive_detail::IsVector<T>::value) {
      using E = typename T::value_type;
      static_assert(std::is_trivially_copyable_v<E>, "vectors are archived as their bytes");
      v.resize(count(sizeof(E)));
      raw(v.data(), v.size() * sizeof(E));
    } else if constexpr (archive_detail::HasArchive<T>::value) {
      v.archive(*this);
    } else {
      static_assert(std::is_trivially_copyable_v<T>, "archive: give the class an archive(Ar&)");
      raw(&v, sizeof v);
    }
  }
  const char* p_;
  const char* end_;
  bool failed_ = false;
};

// The layout of what an archive call would write, not its values: per member a kind and the size
// of its type (a vector's element, not its length), objects bracketed. Two builds whose archived
// classes differ in members or types give different layouts; a checkpoint carries its layout's
// hash so that another build refuses it by name instead of reading shifted bytes.
class ArchiveLayout {
 public:
  static constexpr bool reading = false;
  template <class... T>
  void operator()(T&... values) {
    (one(values), ...);
  }
  const std::string& layout() const { return out_; }

 private:
  template <class T>
  void one(T& v) {
    if constexpr (std::is_same_v<T, std::string>) {
      out_ += "s";
    } else if constexpr (archive_detail::IsVector<T>::value) {
      out_ += "v" + std::to_string(sizeof(typename T::value_type));
    } else if constexpr (archive_detail::HasArchive<T>::value) {
      out_ += "{";
      v.archive(*this);  // the member list, not the values
      out_ += "}";
    } else {
      out_ += "t" + std::to_string(sizeof(T));
    }
  }
  std::string out_;
};

// FNV-1a, 64 bit: the checkpoint's checksum and the state's fingerprint in summary.json.
inline std::uint64_t Fnv1a(const void* data, std::size_t n, std::uint64_t h = 1469598103934665603ull) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

}  // namespace breakout
