#pragma once
// The names table of a setting that picks behaviour: each enum value with the word its YAML key
// spells it by and the label tables and plots show. Config load (ConfigSchema::add) turns the
// word into the value once; product code compares values, and only messages and labels go back
// to words, through this one table per enum.
#include <string>
#include <vector>

#include "core/error.h"

namespace dgrl {

template <class E>
struct EnumName {
  E value;
  const char* name;     // the config's word ("learned")
  const char* display;  // the label tables show ("HRAC")
};

template <class E>
using EnumNames = std::vector<EnumName<E>>;

// "graph, learned, none"
template <class E>
std::string enum_choices(const EnumNames<E>& names) {
  std::string s;
  for (const EnumName<E>& n : names) s += (s.empty() ? "" : ", ") + std::string(n.name);
  return s;
}

// the entry of `value`; a value outside the table is a programming error (dgrl::Error)
template <class E>
const EnumName<E>& enum_entry(const EnumNames<E>& names, E value) {
  for (const EnumName<E>& n : names)
    if (n.value == value) return n;
  throw Error("no name for enum value " + std::to_string(static_cast<int>(value)));
}

template <class E>
const char* enum_name(const EnumNames<E>& names, E value) {
  return enum_entry(names, value).name;
}

template <class E>
const char* enum_display(const EnumNames<E>& names, E value) {
  return enum_entry(names, value).display;
}

// true and *out set when `word` names a value
template <class E>
bool find_enum(const EnumNames<E>& names, const std::string& word, E* out) {
  for (const EnumName<E>& n : names)
    if (word == n.name) {
      *out = n.value;
      return true;
    }
  return false;
}

// The value `word` names; otherwise dgrl::Error
// "<key>: unknown value '<word>' (expected one of {<names>})".
template <class E>
E parse_enum(const EnumNames<E>& names, const std::string& key, const std::string& word) {
  E v{};
  if (find_enum(names, word, &v)) return v;
  throw Error(key + ": unknown value '" + word + "' (expected one of {" + enum_choices(names) +
              "})");
}

}  // namespace dgrl
