#pragma once
// Helpers of the libFuzzer targets (tests/fuzz): the input as a file in a per-process scratch
// folder, and the rule every target checks. A reader given any bytes either reads them or throws
// rlsf::InputError; any other exception escapes LLVMFuzzerTestOneInput and libFuzzer reports it
// as a crash, as it does a memory error, undefined behaviour (the targets are built with
// AddressSanitizer and UndefinedBehaviorSanitizer), a leak or a time-out.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "core/error.h"

namespace rlsf::fuzz {

// A folder of this process's own under the temporary directory (made once).
inline const std::string& ScratchDir() {
  static const std::string dir = [] {
    const std::string path = std::filesystem::temp_directory_path().string() + "/rlsf_fuzz_" +
                             std::to_string(::getpid());
    std::filesystem::create_directories(path);
    return path;
  }();
  return dir;
}

// Writes `bytes` to ScratchDir()/name (replacing it); returns the path.
inline std::string WriteScratch(const std::string& name, std::string_view bytes) {
  const std::string path = ScratchDir() + "/" + name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return path;
}

inline std::string_view AsText(const std::uint8_t* data, std::size_t size) {
  return std::string_view(reinterpret_cast<const char*>(data), size);
}

// Splits `text` at the first occurrence of `separator`: (before, after); no separator: (text, "").
inline std::pair<std::string_view, std::string_view> SplitAt(std::string_view text,
                                                             std::string_view separator) {
  const std::size_t at = text.find(separator);
  if (at == std::string_view::npos) return {text, std::string_view()};
  return {text.substr(0, at), text.substr(at + separator.size())};
}

// Runs `read`; an InputError is the expected refusal of bad input.
template <typename Read>
void ExpectReadOrInputError(Read&& read) {
  try {
    read();
  } catch (const InputError&) {
  }
}

}  // namespace rlsf::fuzz
