#pragma once
// Messages as plain bytes. A message type lists its fields once, in
//     template <class Archive> void fields(Archive& a) { a(x, y, z); }
// and the same list writes it (Writer) and reads it back (Reader), so a new
// field cannot be forgotten on one side. Arithmetic values travel in the
// host's byte order: every node of one run is the same kind of machine.
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include <glm/glm.hpp>

#include "transport/transport.h"

namespace vol2::wire {

// Writes fields; a first pass with `counting` set only adds up the size, so
// that the second writes into one exact allocation.
class Writer {
 public:
  explicit Writer(bool counting = false) : counting_(counting) {}
  template <class... T> void operator()(const T&... v) { (put(v), ...); }
  void reserve(std::size_t n) { out_.reserve(n); }
  std::size_t size() const { return counting_ ? counted_ : out_.size(); }
  Bytes take() { return std::move(out_); }

 private:
  template <class T> void put(const T& v) {
    if constexpr (std::is_arithmetic_v<T> || std::is_enum_v<T>) {
      raw(&v, sizeof v);
    } else if constexpr (std::is_same_v<T, std::string>) {
      put(std::uint64_t(v.size()));
      raw(v.data(), v.size());
    } else if constexpr (std::is_trivially_copyable_v<T>) {  // glm types, plain structs
      raw(&v, sizeof v);
    } else if constexpr (requires { v.size(); v.begin(); }) {
      put(std::uint64_t(v.size()));
      if constexpr (std::is_trivially_copyable_v<typename T::value_type>)
        raw(v.data(), v.size() * sizeof(typename T::value_type));
      else
        for (const auto& x : v) put(x);
    } else {
      const_cast<T&>(v).fields(*this);
    }
  }
  void raw(const void* p, std::size_t n) {
    if (counting_) {
      counted_ += n;
      return;
    }
    const auto* b = static_cast<const std::byte*>(p);
    out_.insert(out_.end(), b, b + n);
  }
  bool counting_;
  std::size_t counted_ = 0;
  Bytes out_;
};

class Reader {
 public:
  explicit Reader(const Bytes& in) : in_(in) {}
  template <class... T> void operator()(T&... v) { (get(v), ...); }
  bool atEnd() const { return at_ == in_.size(); }

 private:
  template <class T> void get(T& v) {
    if constexpr (std::is_arithmetic_v<T> || std::is_enum_v<T>) {
      raw(&v, sizeof v);
    } else if constexpr (std::is_same_v<T, std::string>) {
      v.resize(count(1));
      raw(v.data(), v.size());
    } else if constexpr (std::is_trivially_copyable_v<T>) {
      raw(&v, sizeof v);
    } else if constexpr (requires { v.size(); v.begin(); v.resize(0); }) {
      using E = typename T::value_type;
      // a trivially copyable element takes sizeof(E) bytes, any other at least one
      v.resize(count(std::is_trivially_copyable_v<E> ? sizeof(E) : 1));
      if constexpr (std::is_trivially_copyable_v<E>)
        raw(v.data(), v.size() * sizeof(E));
      else
        for (auto& x : v) get(x);
    } else {
      v.fields(*this);
    }
  }
  // an element count, checked against what is left so that a bad message
  // cannot make us allocate without bound
  std::size_t count(std::size_t elementBytes) {
    std::uint64_t n;
    raw(&n, sizeof n);
    if (elementBytes && n > (in_.size() - at_) / elementBytes) throw std::runtime_error("message truncated");
    return std::size_t(n);
  }
  void raw(void* p, std::size_t n) {
    if (n > in_.size() - at_) throw std::runtime_error("message truncated");
    if (n) std::memcpy(p, in_.data() + at_, n);
    at_ += n;
  }
  const Bytes& in_;
  std::size_t at_ = 0;
};

// The bytes encode(m) gives, counted without writing them.
template <class M> std::size_t encodedSize(const M& m) {
  Writer counting(true);
  counting(M::kType, m);
  return counting.size();
}

template <class M> Bytes encode(const M& m) {
  Writer w;
  w.reserve(encodedSize(m));
  w(M::kType, m);
  return w.take();
}

}  // namespace vol2::wire
