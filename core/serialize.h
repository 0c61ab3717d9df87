#pragma once
// Little binary streams for models and checkpoints: tagged sections of plain values and vectors
// (little-endian, as every supported machine is). A reader throws InputError, naming what it was
// reading, on a truncated stream or an unexpected tag: never a crash, never a silent default.

#include <algorithm>
#include <cstdint>
#include <istream>
#include <ostream>
#include <sstream>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "core/error.h"

namespace rlsf {

// FNV-1a (64 bits) of `size` bytes, continuing from `hash`: the checksum of model files and
// checkpoints.
inline std::uint64_t Fnv1a64(const void* data, std::size_t size,
                             std::uint64_t hash = 0xcbf29ce484222325ULL) {
  const auto* bytes = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < size; ++i) {
    hash ^= bytes[i];
    hash *= 0x100000001b3ULL;
  }
  return hash;
}

class BinaryWriter {
 public:
  explicit BinaryWriter(std::ostream& out) : out_(out) {}
  template <typename T>
  void Pod(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_.write(reinterpret_cast<const char*>(&value), sizeof(T));
  }
  template <typename T>
  void Vector(const std::vector<T>& values) {
    static_assert(std::is_trivially_copyable_v<T>);
    Pod<std::uint64_t>(values.size());
    out_.write(reinterpret_cast<const char*>(values.data()),
               static_cast<std::streamsize>(values.size() * sizeof(T)));
  }
  void String(const std::string& value) {
    Pod<std::uint64_t>(value.size());
    out_.write(value.data(), static_cast<std::streamsize>(value.size()));
  }
  void Tag(const std::string& tag) { String(tag); }

 private:
  std::ostream& out_;
};

class BinaryReader {
 public:
  // `what` names the stream in errors ("cost model file runs/x/cost_model.bin").
  BinaryReader(std::istream& in, std::string what) : in_(in), what_(std::move(what)) {}
  template <typename T>
  T Pod(const char* field) {
    static_assert(std::is_trivially_copyable_v<T>);
    T value{};
    in_.read(reinterpret_cast<char*>(&value), sizeof(T));
    if (!in_) Truncated(field);
    return value;
  }
  // The elements are read a block at a time, so that memory grows with what the stream holds: a
  // corrupt size field is a truncated stream, not an allocation of its size.
  template <typename T>
  std::vector<T> Vector(const char* field, std::uint64_t max_size = 1ULL << 34) {
    const auto size = Pod<std::uint64_t>(field);
    if (size > max_size) Corrupt(field, std::to_string(size) + " elements");
    constexpr std::uint64_t kBlock = (std::uint64_t{1} << 20) / sizeof(T) + 1;  // about 1 MiB
    std::vector<T> values;
    values.reserve(static_cast<std::size_t>(std::min(size, kBlock)));
    for (std::uint64_t done = 0; done < size;) {
      const std::uint64_t count = std::min(size - done, kBlock);
      values.resize(static_cast<std::size_t>(done + count));
      in_.read(reinterpret_cast<char*>(values.data() + done),
               static_cast<std::streamsize>(count * sizeof(T)));
      if (!in_) Truncated(field);
      done += count;
    }
    return values;
  }
  std::string String(const char* field, std::uint64_t max_size = 1 << 20) {
    const auto size = Pod<std::uint64_t>(field);
    if (size > max_size) Corrupt(field, std::to_string(size) + " characters");
    std::string value(size, '\0');
    in_.read(value.data(), static_cast<std::streamsize>(size));
    if (!in_) Truncated(field);
    return value;
  }
  void ExpectTag(const std::string& tag) {
    const std::string found = String("tag", 256);
    if (found != tag) throw InputError(what_, "section '" + found + "'", "section '" + tag + "'");
  }
  [[noreturn]] void Corrupt(const char* field, const std::string& value) {
    throw InputError(what_ + ": " + field, value, "a value written by this library");
  }

 private:
  [[noreturn]] void Truncated(const char* field) {
    throw InputError(what_ + ": " + field, "end of stream", "more data (truncated file?)");
  }
  std::istream& in_;
  std::string what_;
};

// The trailer that ends checkpoints and model files: tag "rlsf-checksum", the size of what precedes
// it and that payload's FNV-1a.
inline std::string ChecksumTrailer(std::string_view payload) {
  std::ostringstream out;
  BinaryWriter writer(out);
  writer.Tag("rlsf-checksum");
  writer.Pod<std::uint64_t>(payload.size());
  writer.Pod<std::uint64_t>(Fnv1a64(payload.data(), payload.size()));
  return out.str();
}

// `bytes` less its trailer, once the trailer matches what precedes it; otherwise InputError naming
// `what` (a file changed or truncated since it was written) and what was `expected`.
inline std::string WithoutChecksumTrailer(const std::string& bytes, const std::string& what,
                                          const std::string& expected) {
  const std::size_t trailer = ChecksumTrailer("").size();
  if (bytes.size() < trailer) {
    throw InputError(what + ": checksum", "missing (the file is truncated)", expected);
  }
  std::string payload = bytes.substr(0, bytes.size() - trailer);
  if (bytes.compare(payload.size(), trailer, ChecksumTrailer(payload)) != 0) {
    throw InputError(what, "a checksum that does not match its content", expected);
  }
  return payload;
}

}  // namespace rlsf
