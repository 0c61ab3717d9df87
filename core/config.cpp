#include "core/config.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <set>
#include <sstream>

#include "core/check.h"
#include "core/error.h"

namespace rlsf::config {
namespace {

std::string Trim(std::string_view text) {
  const auto begin = text.find_first_not_of(" \t\r\n");
  if (begin == std::string_view::npos) return "";
  const auto end = text.find_last_not_of(" \t\r\n");
  return std::string(text.substr(begin, end - begin + 1));
}

std::string Lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

// A string that YAML would read back as itself without quotes: identifier-like, and not a word
// YAML 1.1 or 1.2 readers take for a boolean or null.
bool IsPlainString(const std::string& text) {
  if (text.empty()) return false;
  const unsigned char first = static_cast<unsigned char>(text.front());
  if (!std::isalpha(first) && first != '_' && first != '/') return false;
  for (const char c : text) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (!std::isalnum(u) && c != '_' && c != '-' && c != '.' && c != '/') return false;
  }
  static const std::set<std::string> kReserved = {"true", "false", "yes", "no", "on",
                                                  "off",  "null",  "y",   "n"};
  return kReserved.count(Lower(text)) == 0;
}

std::string QuoteString(const std::string& text) {
  if (IsPlainString(text)) return text;
  std::string quoted = "\"";
  for (const char c : text) {
    switch (c) {
      case '"':
        quoted += "\\\"";
        break;
      case '\\':
        quoted += "\\\\";
        break;
      case '\n':
        quoted += "\\n";
        break;
      case '\t':
        quoted += "\\t";
        break;
      default:
        quoted += c;
    }
  }
  return quoted + "\"";
}

// Shortest text that reads back to the same double, for messages ("0", "1e-08", "0.5").
std::string CompactDouble(double value) {
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

// ---- Parsing and formatting of one scalar, per type.

bool ParseScalar(const std::string& text, bool* out) {
  static const std::set<std::string> kTrue = {"true", "True", "TRUE"};
  static const std::set<std::string> kFalse = {"false", "False", "FALSE"};
  if (kTrue.count(text)) {
    *out = true;
    return true;
  }
  if (kFalse.count(text)) {
    *out = false;
    return true;
  }
  return false;
}

template <typename Int>
bool ParseInteger(const std::string& text, Int* out) {
  std::string_view view(text);
  if (!view.empty() && view.front() == '+') view.remove_prefix(1);
  if (view.empty()) return false;
  Int value{};
  const auto result = std::from_chars(view.data(), view.data() + view.size(), value, 10);
  if (result.ec != std::errc() || result.ptr != view.data() + view.size()) return false;
  *out = value;
  return true;
}
bool ParseScalar(const std::string& text, int* out) { return ParseInteger(text, out); }
bool ParseScalar(const std::string& text, std::int64_t* out) { return ParseInteger(text, out); }
bool ParseScalar(const std::string& text, std::uint64_t* out) { return ParseInteger(text, out); }

bool ParseScalar(const std::string& text, double* out) {
  const std::string lower = Lower(text);
  if (lower == ".inf" || lower == "+.inf") {
    *out = std::numeric_limits<double>::infinity();
    return true;
  }
  if (lower == "-.inf") {
    *out = -std::numeric_limits<double>::infinity();
    return true;
  }
  std::string_view view(text);
  if (!view.empty() && view.front() == '+') view.remove_prefix(1);
  if (view.empty()) return false;
  double value = 0.0;
  const auto result = std::from_chars(view.data(), view.data() + view.size(), value);
  if (result.ec != std::errc() || result.ptr != view.data() + view.size()) return false;
  if (std::isnan(value) || std::isinf(value)) return false;  // only the YAML spellings of inf
  *out = value;
  return true;
}

bool ParseScalar(const std::string& text, std::string* out) {
  *out = text;
  return true;
}

std::string FormatScalar(bool value) { return value ? "true" : "false"; }
std::string FormatScalar(int value) { return std::to_string(value); }
std::string FormatScalar(std::int64_t value) { return std::to_string(value); }
std::string FormatScalar(std::uint64_t value) { return std::to_string(value); }
std::string FormatScalar(double value) { return FormatDouble(value); }
std::string FormatScalar(const std::string& value) { return QuoteString(value); }

template <typename T>
std::string Noun(bool plural) {
  if constexpr (std::is_same_v<T, bool>) {
    return plural ? "booleans" : "true or false";
  } else if constexpr (std::is_same_v<T, double>) {
    return plural ? "numbers" : "a number";
  } else if constexpr (std::is_same_v<T, std::string>) {
    return plural ? "strings" : "a string";
  } else {
    return plural ? "integers" : "an integer";
  }
}

template <typename T>
std::string BoundText(const T& value) {
  if constexpr (std::is_same_v<T, double>) {
    return CompactDouble(value);
  } else {
    return std::to_string(value);
  }
}

// " in [a, b]", " >= a", " < b", or "".
template <typename T>
std::string RangeText(const std::optional<T>& min, bool min_open, const std::optional<T>& max,
                      bool max_open) {
  if (min && max) {
    return " in " + std::string(min_open ? "(" : "[") + BoundText(*min) + ", " + BoundText(*max) +
           (max_open ? ")" : "]");
  }
  if (min) return std::string(min_open ? " > " : " >= ") + BoundText(*min);
  if (max) return std::string(max_open ? " < " : " <= ") + BoundText(*max);
  return "";
}

std::string ChoicesText(const std::vector<std::string>& choices) {
  return "one of: " + JoinNames(choices);
}

std::string Where(const std::string& where, const std::string& key) {
  return where.empty() ? key : where + ": " + key;
}

// ---- YAML to assignments.

std::string LineOf(const std::string& name, const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  if (mark.line < 0) return name;
  return name + " line " + std::to_string(mark.line + 1);
}

RawValue ScalarValue(const YAML::Node& node) {
  RawValue value;
  if (node.IsNull()) {
    value.is_null = true;
  } else {
    value.items.push_back(node.Scalar());
  }
  return value;
}

void Flatten(const YAML::Node& node, const std::string& prefix, const std::string& name,
             const std::string& where, std::vector<Assignment>* out, std::set<std::string>* seen) {
  auto add = [&](const std::string& key, RawValue value, const std::string& at) {
    if (!seen->insert(key).second) {
      throw InputError(at + ": key '" + key + "' is given twice in " + name);
    }
    out->push_back(Assignment{key, std::move(value), at});
  };
  if (node.IsMap()) {
    for (const auto& entry : node) {
      const std::string at = LineOf(name, entry.first);
      if (!entry.first.IsScalar()) throw InputError(at + ": a key must be a plain name");
      const std::string key_text = Trim(entry.first.Scalar());
      if (key_text.empty()) throw InputError(at + ": an empty key");
      const std::string key = prefix.empty() ? key_text : prefix + "." + key_text;
      Flatten(entry.second, key, name, at, out, seen);
    }
    return;
  }
  RLSF_CHECK(!prefix.empty());
  if (node.IsSequence()) {
    RawValue value;
    value.is_list = true;
    for (const auto& item : node) {
      if (!item.IsScalar()) {
        throw InputError(LineOf(name, item) + ": " + prefix +
                         ": a list entry must be a plain value (no nested lists or mappings)");
      }
      value.items.push_back(item.Scalar());
    }
    add(prefix, std::move(value), where);
    return;
  }
  add(prefix, ScalarValue(node), where);
}

}  // namespace

std::string FormatDouble(double value) {
  if (std::isnan(value)) return ".nan";
  if (std::isinf(value)) return value > 0 ? ".inf" : "-.inf";
  std::string text = CompactDouble(value);
  // Make it read as a float everywhere (PyYAML needs a '.' in "1.0e-05").
  const auto exponent = text.find('e');
  const std::string mantissa = text.substr(0, exponent);
  if (mantissa.find('.') == std::string::npos) {
    text.insert(exponent == std::string::npos ? text.size() : exponent, ".0");
  }
  return text;
}

std::string RawValue::Text() const {
  if (is_null) return "null";
  if (!is_list) return items.empty() ? "" : items.front();
  return "[" + JoinNames(items) + "]";
}

// ---- Source.

void Source::AddYamlFile(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw InputError(path, "cannot be opened", "a readable YAML file");
  } catch (const YAML::Exception& e) {
    throw InputError(path + " line " + std::to_string(e.mark.line + 1) +
                     ": YAML syntax error: " + e.msg);
  }
  if (root.IsNull()) return;  // an empty file sets nothing
  if (!root.IsMap()) {
    throw InputError(path, "a " + std::string(root.IsSequence() ? "list" : "scalar"),
                     "a mapping of keys (key: value lines)");
  }
  std::set<std::string> seen;
  Flatten(root, "", path, path, &assignments_, &seen);
}

void Source::AddYamlText(const std::string& text, const std::string& name) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(name + " line " + std::to_string(e.mark.line + 1) +
                     ": YAML syntax error: " + e.msg);
  }
  if (root.IsNull()) return;
  if (!root.IsMap()) throw InputError(name, root.Scalar(), "a mapping of keys (key: value lines)");
  std::set<std::string> seen;
  Flatten(root, "", name, name, &assignments_, &seen);
}

void Source::AddOverride(std::string_view assignment, const std::string& where) {
  const auto equals = assignment.find('=');
  if (equals == std::string_view::npos) {
    throw InputError(where, std::string(assignment), "key=value (for example ppo.gamma=0.9)");
  }
  const std::string key = Trim(assignment.substr(0, equals));
  const std::string text = Trim(assignment.substr(equals + 1));
  if (key.empty()) {
    throw InputError(where, std::string(assignment), "key=value with a key before the '='");
  }
  YAML::Node node;
  try {
    node = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(where + " " + key, text, "a YAML value (" + e.msg + ")");
  }
  std::set<std::string> seen;
  std::vector<Assignment> flat;
  Flatten(node, key, where, where, &flat, &seen);
  for (Assignment& a : flat) a.where = where;
  assignments_.insert(assignments_.end(), flat.begin(), flat.end());
}

std::optional<std::string> Source::FindScalar(const std::string& key) const {
  std::optional<std::string> found;
  for (const Assignment& a : assignments_) {
    if (a.key == key && !a.value.is_list && !a.value.is_null && !a.value.items.empty()) {
      found = a.value.items.front();
    }
  }
  return found;
}

// ---- Field.

void Field::Fail(const std::string& where, const std::string& value_text) const {
  throw InputError(Where(where, key_), value_text, Expected());
}

// ---- ScalarField.

template <typename T>
ScalarField<T>::ScalarField(std::string key, T* value, std::string doc)
    : Field(std::move(key), std::move(doc)), value_(value) {
  RLSF_CHECK(value_ != nullptr) << this->key();
}

template <typename T>
bool ScalarField<T>::InRange(const T& value) const {
  if constexpr (std::is_same_v<T, std::string>) {
    if (non_empty_ && value.empty()) return false;
    return choices_.empty() || std::find(choices_.begin(), choices_.end(), value) != choices_.end();
  } else if constexpr (std::is_same_v<T, bool>) {
    return true;
  } else {
    if constexpr (std::is_same_v<T, double>) {
      if (std::isnan(value)) return false;
      if (std::isinf(value) && !allow_infinity_) return false;
    }
    if (min_ && (min_open_ ? !(value > *min_) : !(value >= *min_))) return false;
    if (max_ && (max_open_ ? !(value < *max_) : !(value <= *max_))) return false;
    return true;
  }
}

template <typename T>
std::string ScalarField<T>::Expected() const {
  if constexpr (std::is_same_v<T, std::string>) {
    if (!choices_.empty()) return ChoicesText(choices_);
    return non_empty_ ? "a non-empty string" : "a string";
  } else if constexpr (std::is_same_v<T, bool>) {
    return Noun<T>(false);
  } else {
    std::string text = Noun<T>(false) + RangeText(min_, min_open_, max_, max_open_);
    if constexpr (std::is_same_v<T, double>) {
      if (allow_infinity_) text += " (.inf allowed)";
    }
    return text;
  }
}

template <typename T>
std::string ScalarField<T>::Format() const {
  return FormatScalar(*value_);
}

template <typename T>
void ScalarField<T>::Parse(const RawValue& value, const std::string& where) {
  if (value.is_null || value.is_list || value.items.size() != 1) Fail(where, value.Text());
  const std::string& text = value.items.front();
  T parsed{};
  if (!ParseScalar(text, &parsed) || !InRange(parsed)) {
    if constexpr (std::is_same_v<T, std::string>) {
      if (!choices_.empty()) {
        throw InputError(Where(where, key()), text,
                         Expected() + " (did you mean '" + NearestName(text, choices_) + "'?)");
      }
    }
    Fail(where, text);
  }
  *value_ = std::move(parsed);
}

template <typename T>
void ScalarField<T>::Check(const std::string& where) const {
  if (!InRange(*value_)) Fail(where, Format());
}

template class ScalarField<bool>;
template class ScalarField<int>;
template class ScalarField<std::int64_t>;
template class ScalarField<std::uint64_t>;
template class ScalarField<double>;
template class ScalarField<std::string>;

// ---- ListField.

template <typename T>
ListField<T>::ListField(std::string key, std::vector<T>* value, std::string doc)
    : Field(std::move(key), std::move(doc)), value_(value) {
  RLSF_CHECK(value_ != nullptr) << this->key();
}

template <typename T>
bool ListField<T>::Valid(const std::vector<T>& values) const {
  if (values.size() < min_size_ || values.size() > max_size_) return false;
  if constexpr (!std::is_same_v<T, std::string>) {
    for (const T& v : values) {
      if constexpr (std::is_same_v<T, double>) {
        if (!std::isfinite(v)) return false;
      }
      if (item_min_ && v < *item_min_) return false;
      if (item_max_ && v > *item_max_) return false;
    }
  }
  return true;
}

template <typename T>
std::string ListField<T>::Expected() const {
  std::string text = "a list of " + Noun<T>(true);
  if (min_size_ > 0 && max_size_ != std::numeric_limits<std::size_t>::max()) {
    text += min_size_ == max_size_ ? " with " + std::to_string(min_size_) + " entries"
                                   : " with " + std::to_string(min_size_) + " to " +
                                         std::to_string(max_size_) + " entries";
  } else if (min_size_ > 0) {
    text +=
        " with at least " + std::to_string(min_size_) + " entr" + (min_size_ == 1 ? "y" : "ies");
  } else if (max_size_ != std::numeric_limits<std::size_t>::max()) {
    text += " with at most " + std::to_string(max_size_) + " entries";
  }
  if constexpr (!std::is_same_v<T, std::string>) {
    const std::string range = RangeText(item_min_, false, item_max_, false);
    if (!range.empty()) text += ", each" + range;
  }
  return text;
}

template <typename T>
std::string ListField<T>::Format() const {
  std::vector<std::string> items;
  for (const T& v : *value_) items.push_back(FormatScalar(v));
  return "[" + JoinNames(items) + "]";
}

template <typename T>
void ListField<T>::Parse(const RawValue& value, const std::string& where) {
  if (value.is_null || !value.is_list) Fail(where, value.Text());
  std::vector<T> parsed(value.items.size());
  for (std::size_t i = 0; i < value.items.size(); ++i) {
    if (!ParseScalar(value.items[i], &parsed[i])) Fail(where, value.Text());
  }
  if (!Valid(parsed)) Fail(where, value.Text());
  *value_ = std::move(parsed);
}

template <typename T>
void ListField<T>::Check(const std::string& where) const {
  if (!Valid(*value_)) Fail(where, Format());
}

template class ListField<int>;
template class ListField<double>;
template class ListField<std::string>;

// ---- ChoiceFieldBase.

std::string ChoiceFieldBase::Expected() const { return ChoicesText(names_); }

std::string ChoiceFieldBase::Format() const {
  const int index = GetIndex();
  return index < 0 ? "\"(unnamed value)\"" : names_[static_cast<std::size_t>(index)];
}

void ChoiceFieldBase::Parse(const RawValue& value, const std::string& where) {
  if (value.is_null || value.is_list || value.items.size() != 1) Fail(where, value.Text());
  const std::string& text = value.items.front();
  const auto found = std::find(names_.begin(), names_.end(), text);
  if (found == names_.end()) {
    throw InputError(Where(where, key()), text,
                     Expected() + " (did you mean '" + NearestName(text, names_) + "'?)");
  }
  SetIndex(static_cast<int>(found - names_.begin()));
}

void ChoiceFieldBase::Check(const std::string& where) const {
  if (GetIndex() < 0) Fail(where, Format());
}

// ---- Fields.

std::string Fields::Key(std::string_view name) const {
  RLSF_CHECK(!name.empty() && name.find('.') == std::string_view::npos &&
             name.find('=') == std::string_view::npos)
      << "config key '" << name << "'";
  return prefix_ + std::string(name);
}

void Fields::AddField(std::unique_ptr<Field> field) {
  RLSF_CHECK(schema_->Find(field->key()) == nullptr && !schema_->IsSection(field->key()))
      << "config key '" << field->key() << "' declared twice";
  schema_->fields_.push_back(std::move(field));
}

Fields Fields::BeginSection(std::string_view name, std::string_view doc) {
  const std::string key = Key(name);
  RLSF_CHECK(schema_->Find(key) == nullptr && !schema_->IsSection(key))
      << "config section '" << key << "' declared twice";
  schema_->sections_.push_back(Schema::SectionInfo{key, std::string(doc)});
  return Fields(schema_, key + ".");
}

void Fields::Check(std::function<void()> check) { schema_->checks_.push_back(std::move(check)); }

// ---- Schema.

const Field* Schema::Find(const std::string& key) const {
  for (const auto& field : fields_) {
    if (field->key() == key) return field.get();
  }
  return nullptr;
}

bool Schema::IsSection(const std::string& key) const {
  return std::any_of(sections_.begin(), sections_.end(),
                     [&](const SectionInfo& s) { return s.key == key; });
}

std::vector<std::string> Schema::Keys() const {
  std::vector<std::string> keys;
  for (const auto& field : fields_) keys.push_back(field->key());
  return keys;
}

void Schema::UnknownKey(const std::string& key, const RawValue& value,
                        const std::string& where) const {
  (void)value;
  const std::vector<std::string> keys = Keys();
  // The same name in another section first (a key put at the wrong level), else the nearest
  // spelling.
  const std::string last = key.substr(key.rfind('.') == std::string::npos ? 0 : key.rfind('.') + 1);
  std::vector<std::string> same_name;
  for (const std::string& k : keys) {
    const std::string k_last = k.substr(k.rfind('.') == std::string::npos ? 0 : k.rfind('.') + 1);
    if (k_last == last) same_name.push_back(k);
  }
  const std::string suggestion =
      same_name.empty() ? NearestName(key, keys) : NearestName(key, same_name);
  std::string message = Where(where, "unknown key '" + key + "'");
  if (!suggestion.empty()) message += " (did you mean '" + suggestion + "'?)";
  throw InputError(message);
}

void Schema::Set(const std::string& key, const RawValue& value, const std::string& where) {
  for (const auto& field : fields_) {
    if (field->key() == key) {
      field->Parse(value, where);
      return;
    }
  }
  if (IsSection(key)) {
    std::vector<std::string> inside;
    for (const auto& field : fields_) {
      if (field->key().rfind(key + ".", 0) == 0) inside.push_back(field->key());
    }
    throw InputError(Where(where, key), value.Text(),
                     "a section (a mapping) of the keys " + JoinNames(inside));
  }
  // "ppo.gamma.x": a field given a mapping.
  for (std::size_t dot = key.rfind('.'); dot != std::string::npos && dot > 0;
       dot = key.rfind('.', dot - 1)) {
    if (const Field* field = Find(key.substr(0, dot))) {
      throw InputError(Where(where, field->key()), "a mapping", field->Expected());
    }
  }
  UnknownKey(key, value, where);
}

void Schema::Apply(const Source& source) {
  for (const Assignment& a : source.assignments()) Set(a.key, a.value, a.where);
}

void Schema::Validate() const {
  for (const auto& field : fields_) field->Check("config");
  for (const auto& check : checks_) check();
}

std::string Schema::ToYaml(const std::string& header_comment) const {
  std::ostringstream out;
  if (!header_comment.empty()) {
    std::istringstream lines(header_comment);
    for (std::string line; std::getline(lines, line);) out << "# " << line << "\n";
  }
  std::vector<std::string> open;  // the sections the last line was in
  for (const auto& field : fields_) {
    std::vector<std::string> path;
    std::string rest = field->key();
    for (std::size_t dot; (dot = rest.find('.')) != std::string::npos;
         rest = rest.substr(dot + 1)) {
      path.push_back(rest.substr(0, dot));
    }
    std::size_t common = 0;
    while (common < open.size() && common < path.size() && open[common] == path[common]) ++common;
    std::string section_key;
    for (std::size_t i = 0; i < common; ++i) section_key += (i ? "." : "") + path[i];
    for (std::size_t i = common; i < path.size(); ++i) {
      section_key += (i ? "." : "") + path[i];
      const std::string indent(2 * i, ' ');
      if (i == 0) out << "\n";
      std::string doc;
      for (const SectionInfo& s : sections_) {
        if (s.key == section_key) doc = s.doc;
      }
      out << indent << path[i] << ":";
      if (!doc.empty()) out << "  # " << doc;
      out << "\n";
    }
    open = path;
    const std::string indent(2 * path.size(), ' ');
    out << indent << rest << ": " << field->Format() << "  # ";
    if (!field->doc().empty()) out << field->doc() << "; ";
    out << field->Expected() << "\n";
  }
  return out.str();
}

std::string Schema::Describe() const {
  std::ostringstream out;
  for (const auto& field : fields_) {
    out << field->key() << " = " << field->Format() << "\n    " << field->Expected();
    if (!field->doc().empty()) out << ". " << field->doc();
    out << "\n";
  }
  return out.str();
}

}  // namespace rlsf::config
