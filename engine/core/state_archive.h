// A run's dynamic state as bytes, for checkpoints (world/world.h save_state / load_state).
//
// One list per class: a checkpointed class writes a template visit over an archive,
//     template <class Self, class A> static void visit(Self& self, A& a) {
//       a.section("name"); a.io(self.x_, "the x"); a.io_as<std::uint64_t>(self.n_, "the count");
//       a.state(self.part_); }
// that save_state calls with an ArchiveWriter (Self const) and load_state with an ArchiveReader,
// so a member is listed once and the two directions cannot drift apart. The reader latches its
// first error: every later read is skipped and status() reports the first thing that failed.
//
// The format is the machine's own: every value is copied as it sits in memory, because a resumed
// run must continue bitwise as the uninterrupted one would, and any conversion (text, a portable
// encoding) is a chance to lose a bit. A checkpoint therefore belongs to one build on one
// architecture; its header (written by the caller) says which. Vectors carry their length, so a
// reader never trusts a count it has not checked against the bytes left: a truncated or garbled
// archive is an error naming what was being read, never a crash or a huge allocation.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "sabodem/engine/core/result.h"

namespace sabodem {

// Values copied bytewise: plain numbers, enums and aggregates of them (Eigen's fixed-size
// vectors, matrices and quaternions are plain arrays of doubles).
template <class T>
constexpr bool kBytewise =
    std::is_standard_layout_v<T> && !std::is_pointer_v<T> && std::is_trivially_destructible_v<T>;

class ArchiveWriter {
 public:
  static constexpr bool kReading = false;
  template <class T>
  void put(const T& v) {
    static_assert(kBytewise<T>, "put(): a plain value");
    bytes(&v, sizeof(T));
  }
  template <class T>
  void put(const std::vector<T>& v) {
    static_assert(kBytewise<T>, "put(vector): a vector of plain values");
    put<std::uint64_t>(v.size());
    if (!v.empty()) bytes(v.data(), v.size() * sizeof(T));
  }
  void put(const std::string& s) {
    put<std::uint64_t>(s.size());
    bytes(s.data(), s.size());
  }
  // A section tag: a reader that finds another tag knows the archive is not what it expects
  // (another version, or a writer and reader that list their state differently).
  void tag(const char* name) { put(std::string(name)); }

  // ---- the visitor's words (state_archive.h's head) ----
  void section(const char* name) { tag(name); }
  template <class T>
  void io(const T& v, const char*) {
    put(v);
  }
  // v stored as Stored (a size_t as 8 bytes on every build)
  template <class Stored, class T>
  void io_as(const T& v, const char*) {
    put<Stored>(static_cast<Stored>(v));
  }
  // a value the reader compares with its own (what the scene fixes)
  template <class T>
  void same(const T& v, const char*) {
    put(v);
  }
  // a part with its own save_state / load_state
  template <class T>
  void state(const T& part) {
    part.save_state(*this);
  }
  bool ok() const { return true; }

  const std::string& data() const { return out_; }
  std::string take() { return std::move(out_); }

 private:
  void bytes(const void* p, std::size_t n) { out_.append(static_cast<const char*>(p), n); }
  std::string out_;
};

class ArchiveReader {
 public:
  static constexpr bool kReading = true;
  ArchiveReader(const char* data, std::size_t size) : p_(data), end_(data + size) {}
  explicit ArchiveReader(const std::string& s) : ArchiveReader(s.data(), s.size()) {}

  template <class T>
  Status get(T& v, const char* what) {
    static_assert(kBytewise<T>, "get(): a plain value");
    return bytes(&v, sizeof(T), what);
  }
  template <class T>
  Status get(std::vector<T>& v, const char* what) {
    static_assert(kBytewise<T>, "get(vector): a vector of plain values");
    std::uint64_t n = 0;
    if (Status s = get(n, what); !s) return s;
    if (n > remaining() / sizeof(T)) return short_read(what);
    v.resize(static_cast<std::size_t>(n));
    return n > 0 ? bytes(v.data(), static_cast<std::size_t>(n) * sizeof(T), what) : Status{};
  }
  Status get(std::string& s, const char* what);
  // Expects the section tag `name` next.
  Status expect(const char* name);
  // The value must equal what this run has: the checkpoint was written by the same scene.
  template <class T>
  Status check(const T& expected, const char* what) {
    T v{};
    if (Status s = get(v, what); !s) return s;
    if (std::memcmp(&v, &expected, sizeof(T)) != 0) return mismatch(what);
    return {};
  }

  std::size_t remaining() const { return static_cast<std::size_t>(end_ - p_); }
  bool done() const { return p_ == end_; }

  // ---- the visitor's words (state_archive.h's head): each is skipped after the first error ----
  void section(const char* name) {
    if (ok()) latch(expect(name));
  }
  template <class T>
  void io(T& v, const char* what) {
    if (ok()) latch(get(v, what));
  }
  template <class Stored, class T>
  void io_as(T& v, const char* what) {
    Stored stored{};
    io(stored, what);
    if (ok()) v = static_cast<T>(stored);
  }
  template <class T>
  void same(const T& expected, const char* what) {
    if (ok()) latch(check(expected, what));
  }
  template <class T>
  void state(T& part) {
    if (ok()) latch(part.load_state(*this));
  }
  // a visitor's own finding (columns of different lengths), kept if it is the first
  void fail(const Error& e) {
    if (ok()) first_ = e;
  }
  bool ok() const { return first_.ok(); }
  Status status() const { return first_; }

 private:
  void latch(const Status& s) {
    if (!s && ok()) first_ = s;
  }
  Status first_;
  Status bytes(void* out, std::size_t n, const char* what);
  Status short_read(const char* what) const;
  Status mismatch(const char* what) const;
  const char* p_;
  const char* end_;
};

}  // namespace sabodem
