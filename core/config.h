#pragma once
// Options structs declared once, serialised everywhere. Each Options struct stays plain data with
// its defaults; one declaration function names its fields (key, pointer to the member, allowed
// range or choices, doc; the unit goes in the key) and that single declaration drives YAML loading,
// `--set key=value` overrides with dotted keys, validation, the resolved config written back as
// YAML with every default spelt out, and the key listing of `rlsf train --list-keys`.
//
//   struct PpoOptions {
//     double gamma = 0.99;
//     int epochs = 10;
//     void DeclareFields(config::Fields& f) {
//       f.Add("gamma", &gamma, "discount of rewards").Range(0.0, 1.0);
//       f.Add("epochs", &epochs, "passes over a rollout").Min(1);
//     }
//   };
//   struct TrainConfig {
//     std::uint64_t seed = 1;
//     PpoOptions ppo;
//     void DeclareFields(config::Fields& f) {
//       f.Add("seed", &seed, "run seed");
//       f.Section("ppo", &ppo, "the PPO update");  // keys ppo.gamma, ppo.epochs
//     }
//   };
//
//   TrainConfig cfg;
//   config::Schema schema(&cfg);           // binds the declarations to cfg
//   config::Source source;
//   source.AddYamlFile("run.yaml");        // ppo: {gamma: 0.9}
//   source.AddOverride("ppo.epochs=4");    // --set
//   schema.Apply(source);                  // cfg.ppo.gamma == 0.9, cfg.ppo.epochs == 4
//   schema.Validate();                     // ranges of values set in code, cross-field checks
//   std::string yaml = schema.ToYaml();    // every key with its value
//
// A struct that is not ours (or that must not depend on this file) is declared by a free function
// passed to Section: f.Section("policy", &cfg.policy, DeclarePolicyFields, "...").
// Errors are InputError: an unknown key names it and suggests the nearest known key; a value of
// the wrong type or out of range names the key, the value and what was expected; every message
// starts with where the value came from ("run.yaml line 7", "--set").

#include <concepts>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace rlsf::config {

// A value as written in a YAML file or after `--set key=`: one scalar, or a list of scalars.
struct RawValue {
  std::vector<std::string> items;  // one item for a scalar
  bool is_list = false;
  bool is_null = false;      // `key:` with nothing after it
  std::string Text() const;  // "0.5", "[64, 64]", "null"
};

// One assignment of a Source: a dotted key, its value, and where it came from.
struct Assignment {
  std::string key;
  RawValue value;
  std::string where;  // "configs/x.yaml line 7", "--set"
};

// The raw inputs of a configuration, in the order they apply: YAML files, then overrides. Kept
// apart from the Schema so that a caller may read a key (the algorithm's name) before it knows
// which struct the rest belongs to.
class Source {
 public:
  // A mapping of keys (nested mappings give dotted keys). A missing file, a YAML syntax error, a
  // non-mapping document, a key given twice in the file, or a nested list is an InputError naming
  // the file and line.
  void AddYamlFile(const std::string& path);
  void AddYamlText(const std::string& text, const std::string& name);
  // "key=value", the value in YAML (`ppo.gamma=0.9`, `policy.hidden_sizes=[64, 64]`,
  // `ppo={gamma: 0.9, epochs: 4}`). Throws InputError on a missing '=' or an empty key.
  void AddOverride(std::string_view assignment, const std::string& where = "--set");

  const std::vector<Assignment>& assignments() const { return assignments_; }
  // The last scalar assigned to `key`, if any.
  std::optional<std::string> FindScalar(const std::string& key) const;

 private:
  std::vector<Assignment> assignments_;
};

// Formats a double so that parsing the text gives the same bits back ("0.99", "1.0e-05", "2.0",
// ".inf"): the resolved config and metrics reproduce values exactly.
std::string FormatDouble(double value);

class Field {
 public:
  Field(std::string key, std::string doc) : key_(std::move(key)), doc_(std::move(doc)) {}
  virtual ~Field() = default;
  Field(const Field&) = delete;
  Field& operator=(const Field&) = delete;

  const std::string& key() const { return key_; }  // dotted: "ppo.gamma"
  const std::string& doc() const { return doc_; }
  const std::string& default_text() const { return default_text_; }  // the value at declaration
  bool resume_safe() const { return resume_safe_; }

  virtual std::string Expected() const = 0;  // "a number in [0, 1]"
  virtual std::string Format() const = 0;    // the current value as YAML
  // Parses, checks and stores `value`; on failure throws InputError("<where>: <key>", value text,
  // Expected()) and leaves the member unchanged.
  virtual void Parse(const RawValue& value, const std::string& where) = 0;
  // Checks the member's current value (it may have been set in code).
  virtual void Check(const std::string& where) const = 0;

 protected:
  [[noreturn]] void Fail(const std::string& where, const std::string& value_text) const;
  void RecordDefault() { default_text_ = Format(); }
  bool resume_safe_ = false;

 private:
  friend class Fields;
  std::string key_;
  std::string doc_;
  std::string default_text_;
};

// bool, int, std::int64_t, std::uint64_t, double, std::string.
template <typename T>
class ScalarField final : public Field {
 public:
  ScalarField(std::string key, T* value, std::string doc);

  // Closed bounds (Min, Max, Range) and open ones (Above, Below), for numbers.
  ScalarField& Min(T bound) requires(!std::is_same_v<T, bool> && !std::is_same_v<T, std::string>) {
    min_ = bound;
    min_open_ = false;
    return *this;
  }
  ScalarField& Max(T bound) requires(!std::is_same_v<T, bool> && !std::is_same_v<T, std::string>) {
    max_ = bound;
    max_open_ = false;
    return *this;
  }
  ScalarField& Range(T low,
                     T high) requires(!std::is_same_v<T, bool> && !std::is_same_v<T, std::string>) {
    // Not Min(low).Max(high): clang 14 instantiates this body for every T of an explicit
    // instantiation and refuses the constrained call.
    min_ = low;
    max_ = high;
    min_open_ = max_open_ = false;
    return *this;
  }
  ScalarField& Above(T bound) requires std::is_same_v<T, double> {
    min_ = bound;
    min_open_ = true;
    return *this;
  }
  ScalarField& Below(T bound) requires std::is_same_v<T, double> {
    max_ = bound;
    max_open_ = true;
    return *this;
  }
  // Accept .inf / -.inf (when in range); a number is finite otherwise. NaN is never accepted.
  ScalarField& AllowInfinity() requires std::is_same_v<T, double> {
    allow_infinity_ = true;
    return *this;
  }
  // Strings: the accepted values (empty: any); NonEmpty: refuse "".
  ScalarField& Choices(std::vector<std::string> choices) requires std::is_same_v<T, std::string> {
    choices_ = std::move(choices);
    return *this;
  }
  ScalarField& NonEmpty() requires std::is_same_v<T, std::string> {
    non_empty_ = true;
    return *this;
  }
  // A resumed run may change this key (iteration budget, checkpoint cadence, display).
  ScalarField& ResumeSafe() {
    resume_safe_ = true;
    return *this;
  }

  std::string Expected() const override;
  std::string Format() const override;
  void Parse(const RawValue& value, const std::string& where) override;
  void Check(const std::string& where) const override;

 private:
  friend class Fields;
  bool InRange(const T& value) const;
  T* value_;
  std::optional<T> min_, max_;
  bool min_open_ = false, max_open_ = false;
  bool allow_infinity_ = false;
  bool non_empty_ = false;
  std::vector<std::string> choices_;
};

// std::vector<int>, std::vector<double>, std::vector<std::string>.
template <typename T>
class ListField final : public Field {
 public:
  ListField(std::string key, std::vector<T>* value, std::string doc);
  ListField& MinSize(std::size_t size) {
    min_size_ = size;
    return *this;
  }
  ListField& MaxSize(std::size_t size) {
    max_size_ = size;
    return *this;
  }
  // Bounds on every entry (numbers).
  ListField& ItemMin(T bound) requires(!std::is_same_v<T, std::string>) {
    item_min_ = bound;
    return *this;
  }
  ListField& ItemMax(T bound) requires(!std::is_same_v<T, std::string>) {
    item_max_ = bound;
    return *this;
  }
  ListField& ResumeSafe() {
    resume_safe_ = true;
    return *this;
  }

  std::string Expected() const override;
  std::string Format() const override;
  void Parse(const RawValue& value, const std::string& where) override;
  void Check(const std::string& where) const override;

 private:
  friend class Fields;
  bool Valid(const std::vector<T>& values) const;
  std::vector<T>* value_;
  std::size_t min_size_ = 0;
  std::size_t max_size_ = std::numeric_limits<std::size_t>::max();
  std::optional<T> item_min_, item_max_;
};

// An enum, read and written by name.
class ChoiceFieldBase : public Field {
 public:
  ChoiceFieldBase(std::string key, std::vector<std::string> names, std::string doc)
      : Field(std::move(key), std::move(doc)), names_(std::move(names)) {}
  ChoiceFieldBase& ResumeSafe() {
    resume_safe_ = true;
    return *this;
  }
  std::string Expected() const override;
  std::string Format() const override;
  void Parse(const RawValue& value, const std::string& where) override;
  void Check(const std::string& where) const override;

 protected:
  virtual int GetIndex() const = 0;  // -1 when the member holds a value without a name
  virtual void SetIndex(int index) = 0;

 private:
  std::vector<std::string> names_;
};

template <typename E>
class EnumField final : public ChoiceFieldBase {
 public:
  EnumField(std::string key, E* value, std::vector<std::pair<std::string, E>> names,
            std::string doc)
      : ChoiceFieldBase(std::move(key), Names(names), std::move(doc)), value_(value) {
    for (auto& entry : names) values_.push_back(entry.second);
  }

 private:
  static std::vector<std::string> Names(const std::vector<std::pair<std::string, E>>& names) {
    std::vector<std::string> result;
    for (const auto& entry : names) result.push_back(entry.first);
    return result;
  }
  int GetIndex() const override {
    for (std::size_t i = 0; i < values_.size(); ++i) {
      if (values_[i] == *value_) return static_cast<int>(i);
    }
    return -1;
  }
  void SetIndex(int index) override { *value_ = values_[static_cast<std::size_t>(index)]; }
  E* value_;
  std::vector<E> values_;
};

class Schema;

// The declaration side: what an Options struct's DeclareFields receives. Keys are relative to the
// section being declared; a Fields is cheap to copy (a schema pointer and a prefix).
class Fields {
 public:
  Fields(Schema* schema, std::string prefix) : schema_(schema), prefix_(std::move(prefix)) {}

  template <typename T>
  auto& Add(std::string_view name, T* value, std::string_view doc) {
    if constexpr (IsVector<T>::value) {
      return Emplace(
          std::make_unique<ListField<typename T::value_type>>(Key(name), value, std::string(doc)));
    } else {
      return Emplace(std::make_unique<ScalarField<T>>(Key(name), value, std::string(doc)));
    }
  }
  template <typename E>
  EnumField<E>& AddEnum(std::string_view name, E* value,
                        std::vector<std::pair<std::string, E>> names, std::string_view doc) {
    return Emplace(
        std::make_unique<EnumField<E>>(Key(name), value, std::move(names), std::string(doc)));
  }

  // A nested section, declared by the struct's own DeclareFields(Fields&) member.
  template <typename S>
  void Section(std::string_view name, S* section, std::string_view doc) requires
      requires(S s, Fields f) {
    s.DeclareFields(f);
  }
  {
    Fields sub = BeginSection(name, doc);
    section->DeclareFields(sub);
  }
  // A nested section declared by a free function (for structs that do not know this file).
  template <typename S, typename Declare>
  void Section(std::string_view name, S* section, Declare&& declare,
               std::string_view doc) requires std::invocable<Declare, Fields&, S&> {
    Fields sub = BeginSection(name, doc);
    declare(sub, *section);
  }

  // A cross-field check run by Schema::Validate (after every field's own check); it throws
  // InputError itself, naming the keys. Key() gives the full key of a field of this section.
  void Check(std::function<void()> check);
  std::string Key(std::string_view name) const;

 private:
  template <typename V>
  struct IsVector : std::false_type {};
  template <typename V>
  struct IsVector<std::vector<V>> : std::true_type {};

  template <typename F>
  F& Emplace(std::unique_ptr<F> field) {
    F& ref = *field;
    static_cast<Field&>(ref).RecordDefault();
    AddField(std::move(field));
    return ref;
  }
  void AddField(std::unique_ptr<Field> field);
  Fields BeginSection(std::string_view name, std::string_view doc);

  Schema* schema_;
  std::string prefix_;  // "" or "ppo."
};

class Schema {
 public:
  // Binds `root`'s declarations (root->DeclareFields) to it; root must outlive the schema.
  template <typename Root>
  explicit Schema(Root* root) requires requires(Root r, Fields f) {
    r.DeclareFields(f);
  }
  {
    Fields fields(this, "");
    root->DeclareFields(fields);
  }
  // Or any declaration function: Schema schema([&](Fields& f) { ... });
  explicit Schema(const std::function<void(Fields&)>& declare) {
    Fields fields(this, "");
    declare(fields);
  }
  Schema(const Schema&) = delete;
  Schema& operator=(const Schema&) = delete;

  // Applies every assignment in order. An unknown key names it and suggests the nearest known
  // one; a section given a scalar, or a field given a mapping, says so.
  void Apply(const Source& source);
  void Set(const std::string& key, const RawValue& value, const std::string& where);
  // Every field's check, then the cross-field checks.
  void Validate() const;

  // The resolved configuration: every key in declaration order, nested by section, with each
  // field's doc and accepted values as comments. Loading it back gives the same values.
  std::string ToYaml(const std::string& header_comment = "") const;
  // One line a key: key, current (default) value, what it accepts, doc.
  std::string Describe() const;

  const Field* Find(const std::string& key) const;
  bool IsSection(const std::string& key) const;
  std::vector<std::string> Keys() const;
  const std::vector<std::unique_ptr<Field>>& fields() const { return fields_; }

 private:
  friend class Fields;
  struct SectionInfo {
    std::string key;  // "ppo" or "ppo.adam"
    std::string doc;
  };
  [[noreturn]] void UnknownKey(const std::string& key, const RawValue& value,
                               const std::string& where) const;
  std::vector<std::unique_ptr<Field>> fields_;
  std::vector<SectionInfo> sections_;
  std::vector<std::function<void()>> checks_;
};

}  // namespace rlsf::config
