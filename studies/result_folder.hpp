// The folder a command's results go to, replaced whole or not at all.
//
// A command writes into a work folder beside DIR and, when it has finished, the work
// folder takes DIR's place in one rename (the old DIR is removed after): a reader of
// DIR sees the earlier results or the new ones, never a mixture, and an unfinished
// command leaves DIR byte for byte as it was.
//
//   ResultFolder rf(out, ResultFolder::Kind::run);  // work folder DIR.partial (locked)
//   write(rf.dir() / "history.csv", ...);
//   rf.commit();                                    // DIR replaced whole
//
// Kind::run keeps an unfinished work folder as DIR.partial (the partial history and
// the interrupt checkpoint of an interrupted, diverged or killed run); Kind::scratch
// removes it (fit, phase, loop, compare: nothing worth keeping).  A second command
// writing the same DIR at once is refused (the work folder is locked with flock).
#pragma once

#include <filesystem>
#include <string>

namespace wr::study {

/// How the user calls the command, for lines to copy: WINGROCK_COMMAND (the ./wingrock
/// script sets it to how it was called), else this executable's path.
std::string command_name();

class ResultFolder {
 public:
  enum class Kind { run, scratch };
  /// `continue_partial`: a run restarted from a checkpoint inside DIR.partial works on
  /// in it (its earlier snapshots and checkpoints kept).  Otherwise a DIR.partial that
  /// holds a checkpoint to continue is refused unless `replace_partial`.
  ResultFolder(const std::filesystem::path& out, Kind kind, bool continue_partial = false,
               bool replace_partial = false);
  ~ResultFolder();
  ResultFolder(const ResultFolder&) = delete;
  ResultFolder& operator=(const ResultFolder&) = delete;

  const std::filesystem::path& dir() const { return work_; }
  const std::filesystem::path& out() const { return out_; }
  /// DIR.partial of a run folder DIR.
  static std::filesystem::path partial_of(const std::filesystem::path& out);
  /// The run folder DIR a checkpoint at DIR/checkpoints/F or DIR.partial/checkpoints/F
  /// belongs to (empty when it lies elsewhere).
  static std::filesystem::path run_folder_of_checkpoint(const std::filesystem::path& checkpoint);
  /// Replaces DIR whole by the work folder.  FileError on failure (DIR untouched).
  void commit();
  bool committed() const { return committed_; }

 private:
  std::filesystem::path out_, work_;
  Kind kind_;
  int lock_fd_ = -1;
  bool committed_ = false;
};

/// `body(c)` with the command's `out` set to a scratch work folder that replaces the
/// command's own `out` whole when body returns (fit, phase, loop, compare).
template <class Command, class Body>
std::string in_result_folder(const Command& command, Body body) {
  ResultFolder rf(command.out, ResultFolder::Kind::scratch);
  Command c = command;
  c.out = rf.dir();
  std::string text = body(c);
  rf.commit();
  return text;
}

}  // namespace wr::study
