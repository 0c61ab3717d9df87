#pragma once
// Errors caused by what a user gave us (config, flags, files, dimensions). The message always
// names the field, the value received and what was expected, so that the CLI can print it as is.

#include <stdexcept>
#include <string>
#include <vector>

namespace rlsf {

class InputError : public std::runtime_error {
 public:
  // "field: got 'value', expected <expected>"
  InputError(const std::string& field, const std::string& value, const std::string& expected);
  // For errors that carry a location of their own, for example "file.csv:12: column 3: ...".
  explicit InputError(const std::string& message);

  const std::string& field() const { return field_; }
  const std::string& value() const { return value_; }
  const std::string& expected() const { return expected_; }

 private:
  std::string field_;
  std::string value_;
  std::string expected_;
};

// The known name closest to `name` by edit distance ("" when `known` is empty): used for
// "did you mean" suggestions.
std::string NearestName(const std::string& name, const std::vector<std::string>& known);

// "a, b, c"
std::string JoinNames(const std::vector<std::string>& names, const std::string& separator = ", ");

}  // namespace rlsf
