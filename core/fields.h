// The options schema: each Options struct lists its fields once, in a `Fields(V& v, Options& o)`
// template beside it, and every visitor reads that one list: the range check below, and (above
// core, with JSON) the readers of --set and sweep specs, the report writer and the option listing.
//
// A visitor V provides, for fields of each kind (key, field, range or choices, help):
//   v.Num(key, double&, Range, help)            finite numbers within a range
//   v.Int(key, int&, Range, help)               whole numbers within a range
//   v.Seed(key, std::uint32_t&, help)           random seeds
//   v.Bool(key, bool&, help)
//   v.Enum(key, E&, std::vector<Choice<E>>, help)  one of named values
//   v.Push(name) / v.Pop()                      enter and leave a nested group ("threshold.")
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "core/types.h"

namespace floorbench {

// An interval of allowed values; open ends exclude the bound, infinite ones are absent.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;

  bool Contains(double x) const {
    return std::isfinite(x) && (lo_open ? x > lo : x >= lo) && (hi_open ? x < hi : x <= hi);
  }
  std::string Text() const {
    std::ostringstream s;
    s.precision(10);
    const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
    if (has_lo && has_hi) {
      s << "in " << (lo_open ? "(" : "[") << lo << ", " << hi << (hi_open ? ")" : "]");
    } else if (has_lo) {
      s << (lo_open ? "> " : ">= ") << lo;
    } else if (has_hi) {
      s << (hi_open ? "< " : "<= ") << hi;
    } else {
      s << "finite";
    }
    return s.str();
  }
};

inline Range AtLeast(double lo) { return {lo, std::numeric_limits<double>::infinity()}; }
inline Range Above(double lo) { return {lo, std::numeric_limits<double>::infinity(), true}; }
inline Range Between(double lo, double hi) { return {lo, hi}; }
inline Range OpenBetween(double lo, double hi) { return {lo, hi, true, true}; }
inline Range AboveUpTo(double lo, double hi) { return {lo, hi, true, false}; }
inline Range AnyNumber() { return {}; }

template <typename E>
struct Choice {
  const char* name;
  E value;
};

// Enters a nested group of fields: its keys are `name.` followed by the group's own.
template <typename V, typename T>
void Nested(V& v, const char* name, T& group) {
  v.Push(name);
  Fields(v, group);
  v.Pop();
}

// The dotted key of a field inside the groups a visitor has entered.
class KeyPath {
 public:
  void Push(const std::string& name) { prefix_.push_back(name); }
  void Pop() { prefix_.pop_back(); }
  std::string Key(const std::string& field) const {
    std::string key;
    for (const std::string& p : prefix_) key += p + ".";
    return key + field;
  }

 private:
  std::vector<std::string> prefix_;
};

// Checks every field against its declared range; throws OptionError with the dotted key.
class RangeChecker : public KeyPath {
 public:
  void Num(const std::string& key, const double& x, const Range& r, const char* = "") const {
    if (!r.Contains(x)) Fail(key, r, x);
  }
  void Int(const std::string& key, const int& x, const Range& r, const char* = "") const {
    if (!r.Contains(x)) Fail(key, r, x);
  }
  void Seed(const std::string&, const std::uint32_t&, const char* = "") const {}
  void Bool(const std::string&, const bool&, const char* = "") const {}
  template <typename E>
  void Enum(const std::string&, const E&, const std::vector<Choice<E>>&, const char* = "") const {}

 private:
  void Fail(const std::string& key, const Range& r, double x) const {
    std::ostringstream s;
    s.precision(10);
    s << "must be " << (std::isfinite(x) ? "" : "a finite number ") << r.Text() << ", not " << x;
    throw OptionError(Key(key), s.str());
  }
};

// The range check of an Options struct's declared fields, for its Check().
template <typename T>
void CheckFields(const T& options) {
  RangeChecker checker;
  // The checker only reads; Fields takes a mutable reference so that readers can share it.
  Fields(checker, const_cast<T&>(options));
}

// group.Check() for a group nested under `name`: its errors name the dotted key.
template <typename T>
void CheckGroup(const char* name, const T& group) {
  try {
    group.Check();
  } catch (const OptionError& e) {
    throw OptionError(std::string(name) + "." + e.key(), e.problem());
  }
}

}  // namespace floorbench
