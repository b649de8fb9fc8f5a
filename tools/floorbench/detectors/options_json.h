// The JSON side of the options schema (core/fields.h): visitors that write every field of an
// Options struct, set fields by dotted key from JSON values, and describe each field.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/fields.h"
#include "core/types.h"

namespace floorbench::detectors {

using Json = nlohmann::json;

// One field of an Options struct, for listings and docs.
struct OptionInfo {
  std::string key;    // dotted: "threshold.mode"
  std::string type;   // number | integer | seed | bool | one of a|b
  std::string range;  // "> 0", "in [0, 1]", "constant|sensor"
  std::string help;
  Json default_value;  // the field's value in a default-constructed struct
};

// Writes every field as nested JSON objects ({"threshold": {"mode": "constant", ...}, ...}).
class JsonWriter {
 public:
  void Push(const std::string& name) { stack_.push_back(name); }
  void Pop() { stack_.pop_back(); }
  void Num(const std::string& key, double& x, const Range&, const char* = "") { At(key) = x; }
  void Int(const std::string& key, int& x, const Range&, const char* = "") { At(key) = x; }
  void Seed(const std::string& key, std::uint32_t& x, const char* = "") { At(key) = x; }
  void Bool(const std::string& key, bool& x, const char* = "") { At(key) = x; }
  template <typename E>
  void Enum(const std::string& key, E& x, const std::vector<Choice<E>>& choices, const char* = "") {
    for (const Choice<E>& c : choices) {
      if (c.value == x) At(key) = c.name;
    }
  }
  Json Take() { return std::move(j_); }

 private:
  Json& At(const std::string& key) {
    Json* node = &j_;
    for (const std::string& s : stack_) node = &(*node)[s];
    return (*node)[key];
  }
  Json j_ = Json::object();
  std::vector<std::string> stack_;
};

// Lists every field with its type, range, help and current value.
class Describer : public KeyPath {
 public:
  void Num(const std::string& key, double& x, const Range& r, const char* help = "") {
    Add(key, "number", r.Text(), help, x);
  }
  void Int(const std::string& key, int& x, const Range& r, const char* help = "") {
    Add(key, "integer", r.Text(), help, x);
  }
  void Seed(const std::string& key, std::uint32_t& x, const char* help = "") {
    Add(key, "seed", "0..4294967295", help, x);
  }
  void Bool(const std::string& key, bool& x, const char* help = "") {
    Add(key, "bool", "true|false", help, x);
  }
  template <typename E>
  void Enum(const std::string& key, E& x, const std::vector<Choice<E>>& choices,
            const char* help = "") {
    std::string names, current;
    for (const Choice<E>& c : choices) {
      names += (names.empty() ? "" : "|") + std::string(c.name);
      if (c.value == x) current = c.name;
    }
    Add(key, "choice", names, help, current);
  }
  std::vector<OptionInfo> Take() { return std::move(fields_); }

 private:
  void Add(const std::string& key, const char* type, const std::string& range, const char* help,
           const Json& value) {
    fields_.push_back({Key(key), type, range, help, value});
  }
  std::vector<OptionInfo> fields_;
};

// Sets the one field whose dotted key is `key` from a JSON value of the field's type; found()
// says whether the key exists. Throws InputError("<source>: <key>: <problem>") on a wrong type;
// ranges are left to Check().
class JsonSetter : public KeyPath {
 public:
  JsonSetter(std::string key, const Json& value, std::string source)
      : key_(std::move(key)), value_(value), source_(std::move(source)) {}
  bool found() const { return found_; }

  void Num(const std::string& key, double& x, const Range&, const char* = "") {
    if (!Match(key)) return;
    if (!value_.is_number()) Fail("must be a number");
    x = value_.get<double>();
  }
  void Int(const std::string& key, int& x, const Range&, const char* = "") {
    if (!Match(key)) return;
    x = static_cast<int>(Whole(-2147483648.0, 2147483647.0));
  }
  void Seed(const std::string& key, std::uint32_t& x, const char* = "") {
    if (!Match(key)) return;
    x = static_cast<std::uint32_t>(Whole(0, 4294967295.0));
  }
  void Bool(const std::string& key, bool& x, const char* = "") {
    if (!Match(key)) return;
    if (!value_.is_boolean()) Fail("must be true or false");
    x = value_.get<bool>();
  }
  template <typename E>
  void Enum(const std::string& key, E& x, const std::vector<Choice<E>>& choices, const char* = "") {
    if (!Match(key)) return;
    std::string names;
    for (const Choice<E>& c : choices) {
      if (value_.is_string() && value_.get<std::string>() == c.name) {
        x = c.value;
        return;
      }
      names += (names.empty() ? "" : ", ") + std::string(c.name);
    }
    Fail("must be one of " + names);
  }

 private:
  bool Match(const std::string& key) {
    if (Key(key) != key_) return false;
    found_ = true;
    return true;
  }
  double Whole(double lo, double hi) const {
    if (!value_.is_number()) Fail("must be a whole number");
    const double x = value_.get<double>();
    if (x != std::floor(x) || x < lo || x > hi)
      Fail("must be a whole number, not " + value_.dump());
    return x;
  }
  [[noreturn]] void Fail(const std::string& problem) const {
    throw InputError(source_ + ": " + key_ + ": " + problem + " (got " + value_.dump() + ")");
  }
  std::string key_;
  const Json& value_;
  std::string source_;
  bool found_ = false;
};

template <typename T>
Json OptionsToJson(const T& options) {
  T copy = options;
  JsonWriter w;
  Fields(w, copy);
  return w.Take();
}

template <typename T>
std::vector<OptionInfo> DescribeOptions(const T& options) {
  T copy = options;
  Describer d;
  Fields(d, copy);
  return d.Take();
}

// Sets field `key` of `options`; false when there is no such field.
template <typename T>
bool SetOption(T* options, const std::string& key, const Json& value, const std::string& source) {
  JsonSetter setter(key, value, source);
  Fields(setter, *options);
  return setter.found();
}

}  // namespace floorbench::detectors
