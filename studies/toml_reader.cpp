#include "studies/toml_reader.hpp"

#include <functional>
#include <sstream>
#include <toml++/toml.h>

#include "core/types.hpp"

namespace wr::study {

struct TomlReader::Impl {
  toml::table root;
  std::set<std::string> used;
  std::string name;

  // The node at a dotted key, or nullptr; marks the key as used.
  const toml::node* get(const std::string& key) {
    used.insert(key);
    return toml::at_path(root, key).node();
  }
};

TomlReader::TomlReader(const std::string& text, const std::string& name) : impl_(std::make_unique<Impl>()) {
  impl_->name = name;
  try {
    impl_->root = toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << "line " << e.source().begin.line << ": " << e.description();
    throw InputError(name, os.str());
  }
}

TomlReader::~TomlReader() = default;
TomlReader::TomlReader(TomlReader&&) noexcept = default;

void TomlReader::set(const std::string& ov) {
  const auto eq = ov.find('=');
  const auto dot = ov.find('.');
  if (eq == std::string::npos || dot == std::string::npos || dot > eq || dot == 0)
    throw InputError("--set " + ov, "expected section.key=value");
  const std::string path = ov.substr(0, eq), val = ov.substr(eq + 1);
  if (path.find('[') != std::string::npos)
    throw InputError("--set " + ov, "a list element cannot be set from the command line; edit the file");
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + val);
  } catch (const toml::parse_error&) {
    parsed = toml::table{{"v", val}};  // a bare word is a string
  }
  // Walk (and make) the tables down to the key's own.
  toml::table* t = &impl_->root;
  std::string rest = path;
  for (auto d = rest.find('.'); d != std::string::npos; d = rest.find('.')) {
    const std::string sec = rest.substr(0, d);
    if (sec.empty()) throw InputError("--set " + ov, "expected section.key=value");
    if (!t->contains(sec)) t->insert(sec, toml::table{});
    toml::table* next = (*t)[sec].as_table();
    if (!next) throw InputError(path.substr(0, path.size() - rest.size() + d), "is not a section");
    t = next;
    rest = rest.substr(d + 1);
  }
  if (rest.empty()) throw InputError("--set " + ov, "expected section.key=value");
  t->insert_or_assign(rest, *parsed.get("v"));
}

bool TomlReader::has(const std::string& key) const { return static_cast<bool>(toml::at_path(impl_->root, key)); }
bool TomlReader::has_table(const std::string& key) const { return toml::at_path(impl_->root, key).is_table(); }

bool TomlReader::number(const std::string& key, double& out) {
  const toml::node* n = impl_->get(key);
  if (!n) return false;
  if (auto v = n->value<double>()) {
    out = *v;
    return true;
  }
  throw InputError(key, "expected a number");
}

bool TomlReader::integer(const std::string& key, int& out, long lo, long hi) {
  const toml::node* n = impl_->get(key);
  if (!n) return false;
  if (!n->is_integer()) throw InputError(key, "expected an integer");
  const int64_t v = *n->value<int64_t>();
  if (v < lo || v > hi)
    throw InputError(key, "must lie in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(v));
  out = static_cast<int>(v);
  return true;
}

bool TomlReader::boolean(const std::string& key, bool& out) {
  const toml::node* n = impl_->get(key);
  if (!n) return false;
  if (auto v = n->value<bool>()) {
    out = *v;
    return true;
  }
  throw InputError(key, "expected true or false");
}

bool TomlReader::text(const std::string& key, std::string& out) {
  const toml::node* n = impl_->get(key);
  if (!n) return false;
  if (auto v = n->value<std::string>()) {
    out = *v;
    return true;
  }
  throw InputError(key, "expected a string");
}

bool TomlReader::numbers(const std::string& key, std::vector<double>& out, size_t need, const std::string& example) {
  const toml::node* n = impl_->get(key);
  if (!n) return false;
  const toml::array* a = n->as_array();
  if (!a) throw InputError(key, "expected a list of numbers, e.g. " + example);
  std::vector<double> v;
  for (const auto& e : *a) {
    auto x = e.value<double>();
    if (!x) throw InputError(key, "expected numbers in the list, e.g. " + example);
    v.push_back(*x);
  }
  if (need && v.size() != need)
    throw InputError(key, "expected " + std::to_string(need) + " numbers, e.g. " + example + ", got " +
                              std::to_string(v.size()));
  out = std::move(v);
  return true;
}

bool TomlReader::integers(const std::string& key, std::vector<int>& out) {
  const toml::node* n = impl_->get(key);
  if (!n) return false;
  const toml::array* a = n->as_array();
  if (!a) throw InputError(key, "expected a list of integers");
  std::vector<int> v;
  for (const auto& e : *a) {
    auto x = e.value<int64_t>();
    if (!x || !e.is_integer()) throw InputError(key, "expected integers in the list");
    if (*x < -1000000 || *x > 1000000) throw InputError(key, "out of range: " + std::to_string(*x));
    v.push_back(static_cast<int>(*x));
  }
  out = std::move(v);
  return true;
}

bool TomlReader::texts(const std::string& key, std::vector<std::string>& out) {
  const toml::node* n = impl_->get(key);
  if (!n) return false;
  const toml::array* a = n->as_array();
  if (!a) throw InputError(key, "expected a list of strings");
  std::vector<std::string> v;
  for (const auto& e : *a) {
    auto x = e.value<std::string>();
    if (!x) throw InputError(key, "expected strings in the list");
    v.push_back(*x);
  }
  out = std::move(v);
  return true;
}

void TomlReader::fail_choice(const std::string& key, const std::string& value, const std::string& list) const {
  throw InputError(key, "expected one of " + list + ", got \"" + value + "\"");
}

void TomlReader::reject_unknown(const std::set<std::string>& ignored) const {
  // Depth-first over the tables: a leaf (or array) key nobody asked for is unknown.
  std::function<void(const toml::table&, const std::string&)> walk = [&](const toml::table& t, const std::string& at) {
    for (auto&& [k, v] : t) {
      const std::string key = at.empty() ? std::string(k.str()) : at + "." + std::string(k.str());
      if (at.empty() && ignored.count(key)) continue;
      if (const toml::table* sub = v.as_table()) {
        if (impl_->used.count(key)) continue;  // a table read as a whole
        walk(*sub, key);
        continue;
      }
      if (const toml::array* arr = v.as_array(); arr && arr->is_array_of_tables() && !impl_->used.count(key)) {
        for (size_t n = 0; n < arr->size(); ++n) walk(*arr->get(n)->as_table(), key + "[" + std::to_string(n) + "]");
        continue;
      }
      if (at.empty()) throw InputError(key, "expected a [section]");
      if (!impl_->used.count(key)) throw InputError(key, "unknown key");
    }
  };
  walk(impl_->root, "");
}

}  // namespace wr::study
