// The one reader of study and tuning files (TOML): typed getters by dotted key
// ("flow.mach", "tune.bounds.frequency"), `--set key=value` overrides, and the
// rejection of every key no getter asked for.  Errors are InputErrors naming the
// key and the value, or the file and line of a syntax error.
#pragma once

#include <memory>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace wr::study {

class TomlReader {
 public:
  /// Parses `text`; `name` names it in syntax errors.
  TomlReader(const std::string& text, const std::string& name);
  ~TomlReader();
  TomlReader(TomlReader&&) noexcept;

  /// "section.key=value" (or "section.table.key=value"); a bare word is a string.
  void set(const std::string& assignment);

  bool has(const std::string& key) const;
  bool has_table(const std::string& key) const;
  // Each getter leaves `out` unchanged when the key is absent and returns whether it
  // was there.  An absent key's value (`out` as it was) is kept as its default in the
  // resolved study, unless `record_default` is false (keys whose absence means
  // something: alternatives, derived values).
  bool number(const std::string& key, double& out, bool record_default = true);
  bool integer(const std::string& key, int& out, long lo = -1000000, long hi = 1000000);
  bool boolean(const std::string& key, bool& out);
  bool text(const std::string& key, std::string& out);
  /// A list of numbers; `need` > 0 fixes its length; `example` shows the form in errors.
  bool numbers(const std::string& key, std::vector<double>& out, size_t need = 0,
               const std::string& example = "[1.0, 2.0]");
  bool integers(const std::string& key, std::vector<int>& out);
  bool texts(const std::string& key, std::vector<std::string>& out);
  /// A string from a fixed set of names, turned into its enum value.
  template <class E>
  bool choice(const std::string& key, E& out, const std::vector<std::pair<std::string, E>>& names) {
    std::string v;
    if (!text_no_default(key, v)) {
      for (const auto& [n, e] : names)
        if (e == out) {
          record_default(key, n);
          break;
        }
      return false;
    }
    std::string list;
    for (const auto& [n, e] : names) {
      if (n == v) {
        out = e;
        return true;
      }
      list += (list.empty() ? "" : ", ") + n;
    }
    fail_choice(key, v, list);
    return false;
  }

  /// Throws InputError at the first key, in sections other than `allowed_extra`,
  /// that no getter asked for (also a top-level value that is not a [section]).
  void reject_unknown(const std::set<std::string>& ignored_sections = {}) const;

  /// Drops the default recorded for an absent key (its absence means something).
  void forget_default(const std::string& key);
  /// Records the value a derived key resolved to (an absent key only).
  void record_value(const std::string& key, double value);
  /// The resolved study: the text's keys (overrides applied) and every absent key
  /// that a getter asked for, with its default; TOML, keys sorted.
  std::string resolved() const;
  /// Every key a getter asked for.
  const std::set<std::string>& asked() const;

 private:
  bool text_no_default(const std::string& key, std::string& out);
  void record_default(const std::string& key, const std::string& value);
  [[noreturn]] void fail_choice(const std::string& key, const std::string& value, const std::string& list) const;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// "; did you mean K?" for the known keys nearest `key` (empty when none is near).
std::string suggestion(const std::string& key, const std::set<std::string>& known);

}  // namespace wr::study
