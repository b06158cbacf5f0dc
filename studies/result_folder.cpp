#include "studies/result_folder.hpp"

#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <system_error>

#include "core/types.hpp"

namespace fs = std::filesystem;

namespace wr::study {

namespace {

[[noreturn]] void fail(const fs::path& p, const std::string& what, int err) {
  throw FileError(p.string(), what + ": " + std::strerror(err));
}

void make_dirs(const fs::path& p) {
  std::error_code ec;
  fs::create_directories(p, ec);
  if (ec) throw FileError(p.string(), "cannot create the folder: " + ec.message());
}

// Scratch work folders of processes that no longer exist (a command killed outright).
void remove_stale_scratch(const fs::path& parent, const std::string& stem) {
  std::error_code ec;
  const std::string head = "." + stem + ".staging-";
  for (const auto& e : fs::directory_iterator(parent, ec)) {
    const std::string n = e.path().filename().string();
    if (n.rfind(head, 0) != 0) continue;
    char* end = nullptr;
    const long pid = std::strtol(n.c_str() + head.size(), &end, 10);
    if (pid <= 0 || *end != '\0') continue;
    if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;
    fs::remove_all(e.path(), ec);
  }
}

// A checkpoint in a work folder that a later run could continue from.
fs::path continuable_checkpoint(const fs::path& work) {
  for (const char* f : {"interrupted.ckpt", "periodic.ckpt"}) {
    const fs::path p = work / "checkpoints" / f;
    if (fs::exists(p)) return p;
  }
  return {};
}

}  // namespace

std::string command_name() {
  const char* c = std::getenv("WINGROCK_COMMAND");
  if (c && *c) return c;
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("wingrock") : self.string();
}

fs::path ResultFolder::partial_of(const fs::path& out) {
  fs::path p = out.lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  p += ".partial";
  return p;
}

fs::path ResultFolder::run_folder_of_checkpoint(const fs::path& checkpoint) {
  const fs::path dir = fs::absolute(checkpoint).lexically_normal().parent_path();
  if (dir.filename() != "checkpoints") return {};
  fs::path run = dir.parent_path();
  const std::string n = run.filename().string();
  const std::string tail = ".partial";
  if (n.size() > tail.size() && n.compare(n.size() - tail.size(), tail.size(), tail) == 0)
    run = run.parent_path() / n.substr(0, n.size() - tail.size());
  return run;
}

ResultFolder::ResultFolder(const fs::path& out, Kind kind, bool continue_partial, bool replace_partial)
    : out_(out.lexically_normal()), kind_(kind) {
  if (out_.filename().empty()) out_ = out_.parent_path();
  if (out_.empty()) out_ = ".";
  const fs::path parent = out_.has_parent_path() ? out_.parent_path() : fs::path(".");
  make_dirs(parent);
  std::error_code ec;
  if (fs::exists(out_, ec) && !fs::is_directory(out_, ec))
    throw FileError(out_.string(), "exists and is not a folder");
  if (kind_ == Kind::scratch) {
    remove_stale_scratch(parent, out_.filename().string());
    work_ = parent / ("." + out_.filename().string() + ".staging-" + std::to_string(::getpid()));
    fs::remove_all(work_, ec);
    make_dirs(work_);
    return;
  }
  work_ = partial_of(out_);
  const bool existed = fs::exists(work_, ec);
  make_dirs(work_);
  lock_fd_ = ::open(work_.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (lock_fd_ < 0) fail(work_, "cannot open the work folder", errno);
  if (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(lock_fd_);
    lock_fd_ = -1;
    if (err == EWOULDBLOCK)
      throw FileError(out_.string(), "another wingrock run is writing this folder (its work folder " + work_.string() +
                                         " is locked); wait for it, or give --out another folder");
    fail(work_, "cannot lock the work folder", err);
  }
  if (existed && !continue_partial) {
    const fs::path ck = continuable_checkpoint(work_);
    if (!ck.empty() && !replace_partial)
      throw FileError(work_.string(), "holds an unfinished run; continue it with `" + command_name() + " run --restart " +
                                          fs::absolute(ck).string() + "`, or remove " + work_.string() +
                                          " to start afresh");
    // An unfinished run that cannot be continued (or one a study replaces): start afresh.
    for (const auto& e : fs::directory_iterator(work_, ec)) fs::remove_all(e.path(), ec);
  }
}

ResultFolder::~ResultFolder() {
  std::error_code ec;
  if (!committed_ && kind_ == Kind::scratch) fs::remove_all(work_, ec);
  if (lock_fd_ >= 0) ::close(lock_fd_);  // releases the lock; an unfinished run stays in DIR.partial
}

void ResultFolder::commit() {
  std::error_code ec;
  if (fs::exists(out_, ec)) {
    // One atomic exchange of the two names, then the old results go.
    if (::renameat2(AT_FDCWD, work_.c_str(), AT_FDCWD, out_.c_str(), RENAME_EXCHANGE) != 0) {
      const int err = errno;
      if (err != EINVAL && err != ENOSYS) fail(out_, "cannot replace the folder", err);
      // A file system without exchange: move the old folder aside, then the new in.
      const fs::path aside = out_.parent_path() / ("." + out_.filename().string() + ".old-" + std::to_string(::getpid()));
      if (::rename(out_.c_str(), aside.c_str()) != 0) fail(out_, "cannot replace the folder", errno);
      if (::rename(work_.c_str(), out_.c_str()) != 0) {
        const int e2 = errno;
        (void)::rename(aside.c_str(), out_.c_str());
        fail(out_, "cannot replace the folder", e2);
      }
      fs::remove_all(aside, ec);
    } else {
      fs::remove_all(work_, ec);  // now the old results
    }
  } else if (::rename(work_.c_str(), out_.c_str()) != 0) {
    fail(out_, "cannot move the results into place", errno);
  }
  committed_ = true;
}

}  // namespace wr::study
