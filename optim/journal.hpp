// The journal of a tuning study: one JSON object a line (journal.jsonl) for every
// evaluation: its tag (which optimisation), index, parameters (by name, and as
// x), the law it belongs to, objective, parts, wall_s, status ("ok", "failed",
// "infeasible") and the
// history file.  Lines are appended and flushed to disk one at a time, so a study
// killed at any point keeps every finished evaluation; `--resume` looks the
// evaluations up instead of redoing them.  Thread-safe.
#pragma once

#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "optim/objective.hpp"

namespace wr::optim {

/// How an evaluation ended: simulated, failed (diverged flow, any error: scored
/// the failure penalty), or infeasible (a constraint violated: not simulated).
enum class Status { ok, failed, infeasible };
const char* status_name(Status s);
/// Throws std::runtime_error on an unknown name.
Status parse_status(const std::string& name);

struct Evaluation {
  std::string tag;
  std::string law;  // the flap law's decay ("none", "decaying", "exponential"), or the stage ("baseline", ...)
  int index = 0;
  std::vector<std::string> names;
  std::vector<double> x;
  Parts parts;
  double wall_s = 0.0;
  Status status = Status::ok;
  std::string message;
  std::string history;  // file with the evaluation's history, relative to the study folder
  std::vector<Parts> conditions;  // a robust design: each condition's parts (parts combines them)
};

class Journal {
 public:
  /// Opens `file`.  resume = false: the file must not exist yet (a finished or
  /// interrupted study is never overwritten).  resume = true: earlier lines are
  /// loaded (an incomplete last line, from a kill mid-write, is dropped).
  Journal(std::filesystem::path file, bool resume);
  std::optional<Evaluation> find(const std::string& tag, const std::vector<double>& x) const;
  /// Appends one line; `sync` also flushes it to the disk (fsync) before returning.
  void append(const Evaluation& e, bool sync = true);
  std::vector<Evaluation> entries() const;
  int loaded() const { return loaded_; }
  const std::filesystem::path& file() const { return file_; }

 private:
  std::filesystem::path file_;
  mutable std::mutex mutex_;
  std::vector<Evaluation> entries_;
  std::map<std::string, size_t> index_;  // tag and the bits of x -> entry
  int loaded_ = 0;
};

std::string to_json_line(const Evaluation& e);
/// Throws std::runtime_error on a malformed line.
Evaluation from_json_line(const std::string& line);

}  // namespace wr::optim
