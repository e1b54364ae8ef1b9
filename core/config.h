#pragma once
// A config schema binds dotted keys ("td3.actor_lr") to fields of plain settings structs, with a
// documented default (the field's initial value), a one-line doc and a valid range. YAML files and
// `key=value` overrides go through it, so unknown keys, wrong types and out-of-range values are
// errors that name the file and key and say what would be valid.
#include <functional>
#include <map>
#include <string>
#include <vector>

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

  bool has(const std::string& key) const { return fields_.count(key) != 0; }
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
  std::vector<std::string> order_;
  void insert(const std::string& key, Field f);
};

}  // namespace dgrl
