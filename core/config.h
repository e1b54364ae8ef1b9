#pragma once
// A config schema binds dotted keys ("td3.actor_lr") to fields of plain settings structs, with a
// documented default (the field's initial value), a one-line doc and a valid range. YAML files and
// `key=value` overrides go through it, so unknown keys, wrong types and out-of-range values are
// errors that name the file and key and say what would be valid.
#include <functional>
#include <map>
#include <string>
#include <type_traits>
#include <vector>

#include "core/enum_names.h"

namespace dgrl {

class ConfigSchema {
 public:
  void add(const std::string& key, double* field, const std::string& doc, double lo, double hi);
  void add(const std::string& key, int* field, const std::string& doc, int lo, int hi);
  void add(const std::string& key, long long* field, const std::string& doc, long long lo,
           long long hi);
  void add(const std::string& key, bool* field, const std::string& doc);
  // choices empty: any string
  void add(const std::string& key, std::string* field, const std::string& doc,
           std::vector<std::string> choices = {});
  // A setting that picks behaviour: YAML spells it by the words of `names`, the field holds the
  // value; another word is the one-line error naming the source, the key and the allowed words.
  template <class E, class = std::enable_if_t<std::is_enum_v<E>>>
  void add(const std::string& key, E* field, const std::string& doc, const EnumNames<E>& names) {
    std::vector<std::string> words;
    for (const EnumName<E>& n : names) words.push_back(n.name);
    add_choice(
        key, doc, std::move(words), [field, &names](size_t i) { *field = names[i].value; },
        [field, &names] {
          for (size_t i = 0; i < names.size(); ++i)
            if (names[i].value == *field) return i;
          throw Error("config: " + std::to_string(static_cast<int>(*field)) +
                      " is no value of its names table");
        });
  }
  // comma-separated list of positive ints, e.g. "256,256"
  // a list of integers >= lo (sizes: lo 1; seeds: lo 0), empty only with allow_empty
  void add(const std::string& key, std::vector<int>* field, const std::string& doc, int lo = 1,
           bool allow_empty = false);

  // Sets one key from its text form. `source` names where the value came from (a file, or
  // "command line") for the error message.
  void set(const std::string& key, const std::string& value, const std::string& source);
  // Applies every leaf of a YAML file (nested maps become dotted keys).
  void load_yaml_file(const std::string& path);
  void load_yaml_text(const std::string& text, const std::string& source);
  // Applies "key=value" strings; `source` names where they came from in errors.
  void apply_overrides(const std::vector<std::string>& overrides,
                       const std::string& source = "command line");

  // A key this version no longer has, at the one value every run that set it used (`kept`, as
  // get() printed it; "a|b" for a key whose old values all mean what this version does): a file
  // or override setting it to such a value loads with the key ignored, so old run records still
  // open; any other value is a one-line error naming the source, the key, `why` (when and why it
  // was removed) and what to do. It is in no keys(), to_yaml() or describe().
  void retire(const std::string& key, const std::string& kept, const std::string& why);
  // the value a retired key was kept at (the first, for "a|b"), or null when `key` is not retired
  const std::string* retired_value(const std::string& key) const;

  // An older name of a section: `old_prefix.X`, in a file or an override, reads and writes the
  // key `new_prefix.X` (a run directory keeps the config.yaml its dgrl wrote, in the names of
  // that version). has() and get() answer for the older names too, so a config hash over a saved
  // file's keys is the one the run was written with; keys(), to_yaml() and describe() name the
  // new keys only, so a config written now uses the new names. A file that sets one key under
  // both names is a one-line error.
  void alias(const std::string& old_prefix, const std::string& new_prefix);

  bool has(const std::string& key) const { return fields_.count(resolve(key)) != 0; }
  std::string get(const std::string& key) const;
  // The resolved config as nested YAML, with each field's doc as a comment.
  std::string to_yaml() const;
  // The same restricted to `only` (keys it names that the schema lacks are ignored).
  std::string to_yaml(const std::vector<std::string>& only) const;
  // "key (type, default/current): doc" lines, for `dgrl train --help-config`.
  std::string describe() const;
  std::vector<std::string> keys() const;
  // The dotted keys a YAML text sets (its leaves), whether or not a schema knows them.
  static std::vector<std::string> keys_in_yaml(const std::string& text, const std::string& source);

 private:
  struct Field {
    std::string type;  // for messages: "float in [0, 1]", "one of {graph, none}", ...
    std::string doc;
    std::function<void(const std::string&, const std::string&)> set;  // (value, where)
    std::function<std::string()> get;
  };
  std::map<std::string, Field> fields_;
  struct Retired {
    std::string kept, why;
    std::string first;  // the first of kept's values: what a run that listed the key hashed
  };
  std::map<std::string, Retired> retired_;
  std::vector<std::pair<std::string, std::string>> aliases_;  // (old prefix., new prefix.)
  std::vector<std::string> order_;
  void insert(const std::string& key, Field f);
  // the key an older name stands for (alias), or key itself
  std::string resolve(const std::string& key) const;
  // a key whose value is one of `words`: set(i) takes the index of the word given, get() returns
  // the index of the current one
  void add_choice(const std::string& key, const std::string& doc, std::vector<std::string> words,
                  std::function<void(size_t)> set, std::function<size_t()> get);
};

}  // namespace dgrl
