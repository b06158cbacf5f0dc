#include "optim/journal.hpp"
#include "core/io/output.hpp"

#include <cerrno>
#include <cstring>

#include <fcntl.h>
#include <unistd.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "core/types.hpp"

namespace wr::optim {

using json = nlohmann::json;

namespace {
std::string key_of(const std::string& tag, const std::vector<double>& x) {
  std::string k = tag;
  for (double v : x) {
    k += '|';
    k.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  return k;
}
}  // namespace

const char* status_name(Status s) {
  switch (s) {
    case Status::ok: return "ok";
    case Status::failed: return "failed";
    case Status::infeasible: return "infeasible";
  }
  return "?";
}

Status parse_status(const std::string& n) {
  if (n == "ok") return Status::ok;
  if (n == "failed") return Status::failed;
  if (n == "infeasible") return Status::infeasible;
  throw std::runtime_error("unknown status \"" + n + "\"");
}

namespace {

json parts_json(const Parts& q) {
  return {{"objective", q.objective}, {"amplitude_deg", q.amplitude_deg}, {"rms_deg", q.rms_deg},
          {"settling_time", q.settling_time}, {"mean_deg", q.mean_deg}, {"effort", q.effort},
          {"peak_flap_deg", q.peak_flap_deg}};
}

// The parts of a journal line (peak_flap_deg is absent from older journals).
Parts parts_of(const json& p, double objective) {
  Parts q;
  q.objective = objective;
  q.amplitude_deg = p.at("amplitude_deg").get<double>();
  q.rms_deg = p.at("rms_deg").get<double>();
  q.settling_time = p.at("settling_time").get<double>();
  q.mean_deg = p.at("mean_deg").get<double>();
  q.effort = p.at("effort").get<double>();
  q.peak_flap_deg = p.value("peak_flap_deg", 0.0);
  return q;
}

}  // namespace

std::string to_json_line(const Evaluation& e) {
  json j;
  j["tag"] = e.tag;
  if (!e.law.empty()) j["law"] = e.law;
  j["index"] = e.index;
  json p = json::object();
  for (size_t i = 0; i < e.x.size() && i < e.names.size(); ++i) p[e.names[i]] = e.x[i];
  j["parameters"] = p;
  j["names"] = e.names;  // the order of x (the object above is sorted by name)
  j["x"] = e.x;
  j["objective"] = e.parts.objective;
  j["parts"] = parts_json(e.parts);
  if (!e.conditions.empty()) {
    json c = json::array();
    for (const Parts& q : e.conditions) c.push_back(parts_json(q));
    j["conditions"] = c;
  }
  j["wall_s"] = e.wall_s;
  j["status"] = status_name(e.status);
  if (!e.message.empty()) j["message"] = e.message;
  if (!e.history.empty()) j["history"] = e.history;
  return j.dump();
}

Evaluation from_json_line(const std::string& line) {
  const json j = json::parse(line);
  Evaluation e;
  e.tag = j.at("tag").get<std::string>();
  e.index = j.at("index").get<int>();
  e.x = j.at("x").get<std::vector<double>>();
  if (j.contains("names"))
    e.names = j.at("names").get<std::vector<std::string>>();
  else
    for (auto it = j.at("parameters").begin(); it != j.at("parameters").end(); ++it) e.names.push_back(it.key());
  e.parts = parts_of(j.at("parts"), j.at("objective").get<double>());
  if (j.contains("conditions"))
    for (const json& c : j.at("conditions")) e.conditions.push_back(parts_of(c, c.at("objective").get<double>()));
  e.wall_s = j.at("wall_s").get<double>();
  e.status = parse_status(j.at("status").get<std::string>());
  if (j.contains("law")) e.law = j.at("law").get<std::string>();
  if (j.contains("message")) e.message = j["message"].get<std::string>();
  if (j.contains("history")) e.history = j["history"].get<std::string>();
  return e;
}

Journal::Journal(std::filesystem::path file, bool resume) : file_(std::move(file)) {
  if (!resume) {
    if (std::filesystem::exists(file_))
      throw InputError(file_.string(), "a journal exists already; continue it with --resume or choose another --out");
    return;
  }
  std::ifstream in(file_);
  if (!in) return;  // nothing to resume: a fresh start
  std::string line;
  int n = 0;
  std::vector<std::string> lines;
  while (std::getline(in, line)) lines.push_back(line);
  for (size_t i = 0; i < lines.size(); ++i) {
    ++n;
    if (lines[i].empty()) continue;
    try {
      entries_.push_back(from_json_line(lines[i]));
    } catch (const std::exception& ex) {
      if (i + 1 == lines.size()) break;  // cut short by a kill: redo that evaluation
      throw InputError(file_.string(), "line " + std::to_string(n) + " is not a journal entry (" + ex.what() + ")");
    }
  }
  loaded_ = static_cast<int>(entries_.size());
  for (size_t i = 0; i < entries_.size(); ++i) index_.emplace(key_of(entries_[i].tag, entries_[i].x), i);
  // Rewrite without a torn last line, so that appends start on a fresh line.
  std::string text;
  for (const auto& e : entries_) text += to_json_line(e) + "\n";
  io::write_atomic(file_, text);  // FileError with the system's reason
}

std::optional<Evaluation> Journal::find(const std::string& tag, const std::vector<double>& x) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = index_.find(key_of(tag, x));
  if (it == index_.end()) return std::nullopt;
  return entries_[it->second];
}

void Journal::append(const Evaluation& e, bool sync) {
  const std::string line = to_json_line(e) + "\n";
  std::lock_guard<std::mutex> lock(mutex_);
  const int fd = ::open(file_.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  if (fd < 0) throw FileError(file_.string(), std::string("cannot open the journal: ") + std::strerror(errno));
  const off_t size = ::lseek(fd, 0, SEEK_END);
  const ssize_t w = ::write(fd, line.data(), line.size());
  const int err = w < 0 ? errno : ENOSPC;
  // A short write (a full disk) leaves no half line for --resume to trip over.
  if (w != static_cast<ssize_t>(line.size()) && size >= 0) (void)::ftruncate(fd, size);
  if (sync) ::fsync(fd);
  ::close(fd);
  if (w != static_cast<ssize_t>(line.size()))
    throw FileError(file_.string(), std::string("cannot write the journal: ") + std::strerror(err));
  index_.emplace(key_of(e.tag, e.x), entries_.size());
  entries_.push_back(e);
}

std::vector<Evaluation> Journal::entries() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return entries_;
}

}  // namespace wr::optim
