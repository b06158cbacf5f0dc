#include "studies/toml_reader.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <ostream>
#include <functional>
#include <sstream>
#include <toml++/toml.h>

#include "core/types.hpp"

namespace wr::study {

struct TomlReader::Impl {
  toml::table root;
  toml::table defaults;  // absent keys a getter asked for, with the value used
  std::set<std::string> used;
  std::string name;

  // Inserts `v` at a dotted key of `t`, making the tables on the way.
  template <class V>
  static void insert_at(toml::table& t, const std::string& key, V&& v) {
    toml::table* at = &t;
    std::string rest = key;
    for (auto d = rest.find('.'); d != std::string::npos; d = rest.find('.')) {
      const std::string sec = rest.substr(0, d);
      if (!at->contains(sec)) at->insert(sec, toml::table{});
      at = (*at)[sec].as_table();
      if (!at) return;
      rest = rest.substr(d + 1);
    }
    at->insert_or_assign(rest, std::forward<V>(v));
  }
  template <class V>
  void record(const std::string& key, V&& v) {
    insert_at(defaults, key, std::forward<V>(v));
  }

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

namespace {

// A value as the file gave it, for messages ("got \"abc\"", "got [1, 2]").
std::string shown(const toml::node& n) {
  std::ostringstream os;
  n.visit([&os](auto&& v) {
    if constexpr (toml::is_table<decltype(v)>)
      os << "a [section]";
    else
      os << v;
  });
  std::string s = os.str();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

}  // namespace

namespace {

// A value as TOML, numbers in their shortest exact form (0.74, not 0.73999999999999999).
void emit_value(std::ostream& os, const toml::node& n) {
  if (const auto* d = n.as_floating_point()) {
    const double v = d->get();
    if (std::isnan(v)) {
      os << "nan";
      return;
    }
    if (std::isinf(v)) {
      os << (v < 0 ? "-inf" : "inf");
      return;
    }
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    const std::string_view str(buf, static_cast<size_t>(r.ptr - buf));
    os << str;
    if (str.find_first_of(".eE") == std::string_view::npos) os << ".0";
    return;
  }
  if (const auto* a = n.as_array()) {
    os << '[';
    for (size_t i = 0; i < a->size(); ++i) {
      if (i) os << ", ";
      emit_value(os, *a->get(i));
    }
    os << ']';
    return;
  }
  n.visit([&os](auto&& v) { os << v; });
}

// Sections and keys sorted; a section's own keys before its subsections.
void emit(std::ostream& os, const toml::table& t, const std::string& at) {
  bool any = false;
  for (auto&& [k, v] : t) {
    const toml::array* arr = v.as_array();
    if (v.is_table() || (arr && arr->is_array_of_tables() && !arr->empty())) continue;
    os << k.str() << " = ";
    emit_value(os, v);
    os << '\n';
    any = true;
  }
  for (auto&& [k, v] : t) {
    const std::string key = at.empty() ? std::string(k.str()) : at + "." + std::string(k.str());
    if (const toml::table* sub = v.as_table()) {
      if (os.tellp() > 0) os << '\n';
      os << '[' << key << "]\n";
      emit(os, *sub, key);
      any = true;
    } else if (const toml::array* arr = v.as_array(); arr && arr->is_array_of_tables() && !arr->empty()) {
      for (size_t n = 0; n < arr->size(); ++n) {
        os << "\n[[" << key << "]]\n";
        emit(os, *arr->get(n)->as_table(), key);
      }
      any = true;
    }
  }
  (void)any;
}

}  // namespace

bool TomlReader::number(const std::string& key, double& out, bool record_default) {
  const toml::node* n = impl_->get(key);
  if (!n) {
    if (record_default) impl_->record(key, out);
    return false;
  }
  if (auto v = n->value<double>()) {
    out = *v;
    return true;
  }
  throw InputError(key, "expected a number, got " + shown(*n));
}

bool TomlReader::integer(const std::string& key, int& out, long lo, long hi) {
  const toml::node* n = impl_->get(key);
  if (!n) {
    impl_->record(key, static_cast<int64_t>(out));
    return false;
  }
  if (!n->is_integer()) throw InputError(key, "expected an integer, got " + shown(*n));
  const int64_t v = *n->value<int64_t>();
  if (v < lo || v > hi)
    throw InputError(key, "must lie in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(v));
  out = static_cast<int>(v);
  return true;
}

bool TomlReader::boolean(const std::string& key, bool& out) {
  const toml::node* n = impl_->get(key);
  if (!n) {
    impl_->record(key, out);
    return false;
  }
  if (auto v = n->value<bool>()) {
    out = *v;
    return true;
  }
  throw InputError(key, "expected true or false, got " + shown(*n));
}

bool TomlReader::text(const std::string& key, std::string& out) {
  if (text_no_default(key, out)) return true;
  impl_->record(key, out);
  return false;
}

bool TomlReader::text_no_default(const std::string& key, std::string& out) {
  const toml::node* n = impl_->get(key);
  if (!n) return false;
  if (auto v = n->value<std::string>()) {
    out = *v;
    return true;
  }
  throw InputError(key, "expected a string, got " + shown(*n));
}

void TomlReader::record_default(const std::string& key, const std::string& value) { impl_->record(key, value); }

void TomlReader::record_value(const std::string& key, double value) {
  if (!has(key)) impl_->record(key, value);
}

void TomlReader::forget_default(const std::string& key) {
  const auto d = key.rfind('.');
  toml::node* t = d == std::string::npos ? &impl_->defaults : impl_->defaults.at_path(key.substr(0, d)).node();
  if (toml::table* tt = t ? t->as_table() : nullptr) tt->erase(key.substr(d == std::string::npos ? 0 : d + 1));
}

const std::set<std::string>& TomlReader::asked() const { return impl_->used; }

std::string TomlReader::resolved() const {
  toml::table all = impl_->root;
  std::function<void(const toml::table&, const std::string&)> add = [&](const toml::table& t, const std::string& at) {
    for (auto&& [k, v] : t) {
      const std::string key = at.empty() ? std::string(k.str()) : at + "." + std::string(k.str());
      if (const toml::table* sub = v.as_table())
        add(*sub, key);
      else if (!toml::at_path(all, key))
        v.visit([&](auto&& x) { Impl::insert_at(all, key, x); });
    }
  };
  add(impl_->defaults, "");
  std::ostringstream os;
  emit(os, all, "");
  return os.str();
}

bool TomlReader::numbers(const std::string& key, std::vector<double>& out, size_t need, const std::string& example) {
  const toml::node* n = impl_->get(key);
  if (!n) {
    toml::array d;
    for (double x : out) d.push_back(x);
    impl_->record(key, std::move(d));
    return false;
  }
  const toml::array* a = n->as_array();
  if (!a) throw InputError(key, "expected a list of numbers, e.g. " + example + ", got " + shown(*n));
  std::vector<double> v;
  for (const auto& e : *a) {
    auto x = e.value<double>();
    if (!x) throw InputError(key, "expected numbers in the list, e.g. " + example + ", got " + shown(e));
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
  if (!n) {
    toml::array d;
    for (int x : out) d.push_back(static_cast<int64_t>(x));
    impl_->record(key, std::move(d));
    return false;
  }
  const toml::array* a = n->as_array();
  if (!a) throw InputError(key, "expected a list of integers, got " + shown(*n));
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
  if (!n) {
    toml::array d;
    for (const std::string& x : out) d.push_back(x);
    impl_->record(key, std::move(d));
    return false;
  }
  const toml::array* a = n->as_array();
  if (!a) throw InputError(key, "expected a list of strings, got " + shown(*n));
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

namespace {

size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

std::string leaf(const std::string& key) {
  const auto d = key.rfind('.');
  return d == std::string::npos ? key : key.substr(d + 1);
}

}  // namespace

std::string suggestion(const std::string& key, const std::set<std::string>& known) {
  // The nearest known keys by edit distance, and the same key in another section.
  std::vector<std::pair<size_t, std::string>> near;
  const size_t limit = std::max<size_t>(2, key.size() / 4);
  for (const std::string& k : known) {
    const size_t d = edit_distance(key, k);
    if (d <= limit || (leaf(k) == leaf(key) && k != key)) near.emplace_back(leaf(k) == leaf(key) ? 1 : d, k);
  }
  if (near.empty()) return "";
  std::sort(near.begin(), near.end());
  std::string out = "; did you mean " + near[0].second;
  for (size_t n = 1; n < near.size() && n < 3 && near[n].first == near[0].first; ++n) out += " or " + near[n].second;
  return out + "?";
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
      if (!impl_->used.count(key)) throw InputError(key, "unknown key" + suggestion(key, impl_->used));
    }
  };
  walk(impl_->root, "");
}

}  // namespace wr::study
