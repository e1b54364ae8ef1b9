#include "core/config.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <limits>
#include <set>
#include <sstream>
#include <vector>

#include "core/error.h"

namespace dgrl {
namespace {

std::string fmt_double(double v) {
  std::ostringstream os;
  os << std::setprecision(17) << v;
  std::string s = os.str();
  // keep it readable: shortest form that round-trips
  for (int p = 1; p <= 17; ++p) {
    std::ostringstream t;
    t << std::setprecision(p) << v;
    if (std::strtod(t.str().c_str(), nullptr) == v) return t.str();
  }
  return s;
}

[[noreturn]] void bad(const std::string& where, const std::string& key, const std::string& value,
                      const std::string& type) {
  throw Error(where + ": " + key + ": invalid value '" + value + "' (expected " + type + ")");
}

size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string last_part(const std::string& key) {
  const size_t dot = key.rfind('.');
  return dot == std::string::npos ? key : key.substr(dot + 1);
}

// The keys a mistyped one most likely meant: a typo in the last component ("low.hiden") counts
// three times a misplaced section ("train.total_steps" for "total_steps"). One or two names
// (two when they score within one edit), or none when nothing is close.
std::string closest_key(const std::vector<std::string>& keys, const std::string& key) {
  const std::string last = last_part(key);
  std::vector<std::pair<size_t, std::string>> scored;
  for (const auto& k : keys) {
    const size_t dl = edit_distance(last_part(k), last), df = edit_distance(k, key);
    if (dl > std::max<size_t>(2, last.size() / 3) && df > key.size() / 3) continue;
    scored.emplace_back(3 * dl + df, k);
  }
  if (scored.empty()) return {};
  std::stable_sort(scored.begin(), scored.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::string hint = "'" + scored[0].second + "'";
  if (scored.size() > 1 && scored[1].first <= scored[0].first + 1)
    hint += " or '" + scored[1].second + "'";
  return hint;
}

// A YAML document, or one error line naming the source and the line of the syntax error.
YAML::Node parse_yaml(const std::string& text, const std::string& source) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw Error(source + ": line " + std::to_string(e.mark.line + 1) +
                ": YAML syntax error: " + e.msg);
  }
}

void flatten(const YAML::Node& node, const std::string& prefix,
             std::vector<std::pair<std::string, YAML::Node>>* out) {
  if (node.IsMap()) {
    for (const auto& kv : node) {
      if (!kv.first.IsScalar())
        throw Error("line " + std::to_string(kv.first.Mark().line + 1) +
                    ": keys must be plain names");
      std::string k = kv.first.as<std::string>();
      flatten(kv.second, prefix.empty() ? k : prefix + "." + k, out);
    }
  } else {
    out->emplace_back(prefix, node);
  }
}

// Integers are parsed exactly; failing that, as doubles, so that 1e5-style values (common in RL
// configs) work.
template <typename T>
std::function<void(const std::string&, const std::string&)> integer_setter(
    const std::string& key, T* field, T lo, T hi, const std::string& type) {
  return [=](const std::string& v, const std::string& where) {
    char* end = nullptr;
    errno = 0;
    long long n = std::strtoll(v.c_str(), &end, 10);
    bool ok = !v.empty() && *end == '\0' && errno == 0;
    if (!ok && !v.empty()) {
      errno = 0;
      double d = std::strtod(v.c_str(), &end);
      ok = *end == '\0' && errno == 0 && d == std::floor(d) && std::abs(d) < 9e15;
      n = ok ? static_cast<long long>(d) : 0;
    }
    if (!ok || n < lo || n > hi) bad(where, key, v, type);
    *field = static_cast<T>(n);
  };
}

}  // namespace

void ConfigSchema::insert(const std::string& key, Field f) {
  if (fields_.count(key)) throw Error("config schema: key '" + key + "' registered twice");
  fields_[key] = std::move(f);
  order_.push_back(key);
}

void ConfigSchema::add(const std::string& key, double* field, const std::string& doc, double lo,
                       double hi) {
  std::string type = "a number in [" + fmt_double(lo) + ", " + fmt_double(hi) + "]";
  insert(key,
         {type, doc,
          [=](const std::string& v, const std::string& where) {
            char* end = nullptr;
            errno = 0;
            double d = std::strtod(v.c_str(), &end);
            if (v.empty() || *end != '\0' || errno != 0 || !std::isfinite(d) || d < lo || d > hi)
              bad(where, key, v, type);
            *field = d;
          },
          [=] { return fmt_double(*field); }});
}

void ConfigSchema::add(const std::string& key, long long* field, const std::string& doc,
                       long long lo, long long hi) {
  std::string type = "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  insert(key, {type, doc, integer_setter(key, field, lo, hi, type),
               [=] { return std::to_string(*field); }});
}

void ConfigSchema::add(const std::string& key, int* field, const std::string& doc, int lo, int hi) {
  std::string type = "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  insert(key, {type, doc, integer_setter(key, field, lo, hi, type),
               [=] { return std::to_string(*field); }});
}

void ConfigSchema::add(const std::string& key, bool* field, const std::string& doc) {
  std::string type = "true or false";
  insert(key, {type, doc,
               [=](const std::string& v, const std::string& where) {
                 if (v == "true" || v == "True" || v == "1")
                   *field = true;
                 else if (v == "false" || v == "False" || v == "0")
                   *field = false;
                 else
                   bad(where, key, v, type);
               },
               [=] { return std::string(*field ? "true" : "false"); }});
}

void ConfigSchema::add(const std::string& key, std::string* field, const std::string& doc,
                       std::vector<std::string> choices) {
  std::string type = "a string";
  if (!choices.empty()) {
    type = "one of {";
    for (size_t i = 0; i < choices.size(); ++i) type += (i ? ", " : "") + choices[i];
    type += "}";
  }
  insert(key, {type, doc,
               [=](const std::string& v, const std::string& where) {
                 if (!choices.empty()) {
                   bool ok = false;
                   for (const auto& c : choices) ok = ok || c == v;
                   if (!ok) bad(where, key, v, type);
                 }
                 *field = v;
               },
               [=] { return *field; }});
}

void ConfigSchema::add_choice(const std::string& key, const std::string& doc,
                              std::vector<std::string> words, std::function<void(size_t)> set,
                              std::function<size_t()> get) {
  std::string type = "one of {";
  for (size_t i = 0; i < words.size(); ++i) type += (i ? ", " : "") + words[i];
  type += "}";
  insert(key, {type, doc,
               [=](const std::string& v, const std::string& where) {
                 for (size_t i = 0; i < words.size(); ++i)
                   if (words[i] == v) return set(i);
                 bad(where, key, v, type);
               },
               [=] { return words[get()]; }});
}

void ConfigSchema::add(const std::string& key, std::vector<int>* field, const std::string& doc,
                       int lo, bool allow_empty) {
  std::string type = lo > 0 ? "a comma-separated list of positive integers, e.g. 256,256"
                            : "a list of integers >= " + std::to_string(lo) + ", e.g. [0, 1, 2]";
  if (allow_empty) type += " (or [] for none)";
  insert(key, {type, doc,
               [=](const std::string& v, const std::string& where) {
                 std::vector<int> out;
                 std::string s = v;
                 // accept YAML flow lists "[256, 256]" as well as "256,256"
                 for (char& c : s)
                   if (c == '[' || c == ']' || c == ' ') c = ',';
                 std::stringstream ss(s);
                 std::string tok;
                 while (std::getline(ss, tok, ',')) {
                   if (tok.empty()) continue;
                   char* end = nullptr;
                   long n = std::strtol(tok.c_str(), &end, 10);
                   if (*end != '\0' || n < lo || n > (lo > 0 ? 1 << 16 : 1 << 30))
                     bad(where, key, v, type);
                   out.push_back(static_cast<int>(n));
                 }
                 if (out.empty() && !allow_empty) bad(where, key, v, type);
                 *field = out;
               },
               [=] {
                 std::string s;
                 for (size_t i = 0; i < field->size(); ++i)
                   s += (i ? "," : "") + std::to_string((*field)[i]);
                 return field->empty() ? std::string("[]") : s;
               }});
}

void ConfigSchema::retire(const std::string& key, const std::string& kept, const std::string& why) {
  if (fields_.count(key) || retired_.count(key))
    throw Error("config schema: key '" + key + "' registered twice");
  retired_[key] = {kept, why, kept.substr(0, kept.find('|'))};
}

const std::string* ConfigSchema::retired_value(const std::string& key) const {
  auto it = retired_.find(key);
  return it == retired_.end() ? nullptr : &it->second.first;
}

void ConfigSchema::set(const std::string& key, const std::string& value,
                       const std::string& source) {
  if (auto r = retired_.find(key); r != retired_.end()) {
    // a kept value ("a|b": either) in any spelling the key's type accepted: 2, 2.0 and 2e0;
    // false, False, 0
    auto same = [&](const std::string& v, const std::string& kept) {
      if (v == kept) return true;
      if (kept == "true") return v == "True" || v == "1";
      if (kept == "false") return v == "False" || v == "0";
      char* end = nullptr;
      const double d = std::strtod(v.c_str(), &end);
      return !v.empty() && *end == '\0' && d == std::strtod(kept.c_str(), nullptr);
    };
    std::string listed;
    for (size_t at = 0; at <= r->second.kept.size();) {
      size_t bar = r->second.kept.find('|', at);
      if (bar == std::string::npos) bar = r->second.kept.size();
      const std::string kept = r->second.kept.substr(at, bar - at);
      if (same(value, kept)) return;
      listed += (listed.empty() ? "" : " or ") + kept;
      at = bar + 1;
    }
    throw Error(source + ": " + key + ": " + r->second.why + "; it is accepted only at " + listed +
                " (and ignored), not at '" + value +
                "': delete the key, or run a dgrl built before its removal");
  }
  auto it = fields_.find(resolve(key));
  if (it == fields_.end()) {
    // a typo under an older name is told the new name it meant
    std::string hint = closest_key(order_, resolve(key));
    throw Error(source + ": unknown key '" + key + "'" +
                (hint.empty() ? std::string(" (see `dgrl train --help-config` for valid keys)")
                              : " (did you mean " + hint + "?)"));
  }
  it->second.set(value, source);
}

void ConfigSchema::load_yaml_text(const std::string& text, const std::string& source) {
  const YAML::Node root = parse_yaml(text, source);
  if (root.IsNull()) return;
  if (!root.IsMap()) throw Error(source + ": the top level must be a map of keys to values");
  std::vector<std::pair<std::string, YAML::Node>> leaves;
  try {
    flatten(root, "", &leaves);
  } catch (const Error& e) {
    throw Error(source + ": " + e.what());
  }
  std::map<std::string, std::string> spelled;  // each key set so far, by the name it was set as
  for (auto& [key, node] : leaves) {
    std::string where = source + ":" + std::to_string(node.Mark().line + 1);
    auto [first, fresh] = spelled.emplace(resolve(key), key);
    if (!fresh && first->second != key)
      throw Error(where + ": " + key + ": " + first->second + " sets it too (one is an older " +
                  "name of " + first->first + "); keep only " + first->first);
    std::string value;
    if (node.IsScalar()) {
      value = node.as<std::string>();
    } else if (node.IsSequence()) {
      for (size_t i = 0; i < node.size(); ++i) {
        if (!node[i].IsScalar()) throw Error(where + ": " + key + ": nested lists are not valid");
        value += (i ? "," : "") + node[i].as<std::string>();
      }
    } else if (node.IsNull()) {
      throw Error(where + ": " + key + ": missing value");
    }
    set(key, value, where);
  }
}

void ConfigSchema::load_yaml_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot read config file (does it exist?)");
  std::stringstream ss;
  ss << in.rdbuf();
  load_yaml_text(ss.str(), path);
}

void ConfigSchema::apply_overrides(const std::vector<std::string>& overrides,
                                   const std::string& source) {
  for (const auto& o : overrides) {
    auto eq = o.find('=');
    if (eq == std::string::npos || eq == 0)
      throw Error(source + ": override '" + o + "' is not of the form key=value");
    set(o.substr(0, eq), o.substr(eq + 1), source);
  }
}

void ConfigSchema::alias(const std::string& old_prefix, const std::string& new_prefix) {
  aliases_.emplace_back(old_prefix + ".", new_prefix + ".");
}

std::string ConfigSchema::resolve(const std::string& key) const {
  for (const auto& [from, to] : aliases_)
    if (key.compare(0, from.size(), from) == 0) return to + key.substr(from.size());
  return key;
}

std::string ConfigSchema::get(const std::string& key) const {
  auto it = fields_.find(resolve(key));
  if (it == fields_.end()) throw Error("config: unknown key '" + key + "'");
  return it->second.get();
}

std::vector<std::string> ConfigSchema::keys() const { return order_; }

std::vector<std::string> ConfigSchema::keys_in_yaml(const std::string& text,
                                                    const std::string& source) {
  const YAML::Node root = parse_yaml(text, source);
  std::vector<std::pair<std::string, YAML::Node>> leaves;
  if (root.IsMap()) {
    try {
      flatten(root, "", &leaves);
    } catch (const Error& e) {
      throw Error(source + ": " + e.what());
    }
  }
  std::vector<std::string> out;
  for (const auto& kv : leaves) out.push_back(kv.first);
  return out;
}

std::string ConfigSchema::to_yaml() const { return to_yaml(order_); }

std::string ConfigSchema::to_yaml(const std::vector<std::string>& only) const {
  // Emit keys grouped by their dotted prefix, in registration order of first appearance.
  std::set<std::string> wanted(only.begin(), only.end());
  YAML::Emitter out;
  out << YAML::BeginMap;
  std::vector<std::string> opened;
  for (const auto& key : order_) {
    if (!wanted.count(key)) continue;
    std::vector<std::string> parts;
    std::stringstream ss(key);
    std::string p;
    while (std::getline(ss, p, '.')) parts.push_back(p);
    std::vector<std::string> prefix(parts.begin(), parts.end() - 1);
    size_t common = 0;
    while (common < opened.size() && common < prefix.size() && opened[common] == prefix[common])
      ++common;
    for (size_t i = opened.size(); i > common; --i) out << YAML::EndMap;
    opened.resize(common);
    for (size_t i = common; i < prefix.size(); ++i) {
      out << YAML::Key << prefix[i] << YAML::Value << YAML::BeginMap;
      opened.push_back(prefix[i]);
    }
    const Field& f = fields_.at(key);
    out << YAML::Key << parts.back() << YAML::Value << f.get() << YAML::Comment(f.doc);
  }
  for (size_t i = 0; i < opened.size(); ++i) out << YAML::EndMap;
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

std::string ConfigSchema::describe() const {
  std::string s;
  for (const auto& key : order_) {
    const Field& f = fields_.at(key);
    s += key + " = " + f.get() + "  (" + f.type + ")\n    " + f.doc + "\n";
  }
  return s;
}

}  // namespace dgrl
