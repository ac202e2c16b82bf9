#pragma once
/// @file
/// Writing files where a reader, a crash or a second sdre may look: the one atomic file writer
/// and the one output folder (`sdre run --out`, `sdre paper`, `sdre sweep --out`). What they
/// guarantee:
///  - a file written by WriteFileAtomically() is, at its path, either the old one or the complete
///    new one, also after a power loss (the data reach the disk before the rename, the rename
///    before the call returns);
///  - an OutputFolder holds one run's files at a time, next to the user's own, and a crash at any
///    point leaves either the old run's files or the new run's, never a mix that summary.json
///    does not describe.
/// Errors are WriteError exceptions that name the path and say why (the system's errno text).

#include <filesystem>
#include <functional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace sdre {

/// A file or directory of the output could not be written (the only failure the command line
/// reports with exit code 3).
class WriteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Writes `text` to `path` so that no reader ever sees half a file: into a new temporary file in
/// the same directory ("NAME.<pid>.<n>.tmp", created exclusively, mode 0666 less the umask, as a
/// plain open gives), fsync(2) of it, rename(2) over `path`, fsync of the directory. On any
/// failure the temporary is removed and `path` is as it was.
/// @throws WriteError "cannot write PATH: <errno text>" (or "cannot rename ...").
void WriteFileAtomically(const std::filesystem::path& path, const std::string& text);

/// Puts a complete file `written` in place of `target` in the same directory (a program's output
/// written under a temporary name): fsync of `written`, rename over `target`, fsync of the
/// directory. @throws WriteError naming both paths; `written` is then left for the caller.
void ReplaceFileAtomically(const std::filesystem::path& written, const std::filesystem::path& target);

/// fsync(2) of a directory, so that the renames and removals in it survive a power loss.
/// @throws WriteError "cannot sync the directory DIR: ...".
void SyncDirectory(const std::filesystem::path& dir);

/// A folder that holds one run's output files next to files of the user's own. The folder keeps
/// a manifest (DIR/.sdre-manifest, one file name a line) of the files its last run wrote; the
/// next run replaces exactly those and leaves every other file alone. A run's files are first
/// written into a staging folder (DIR/.sdre-staging) and only Commit() touches DIR:
///  1. the manifest becomes the union of the earlier run's files and the new ones and the
///     earlier "last" file (summary.json) is removed, so that a crash from here on is finished
///     by the next run's clean-up and no summary.json describes a folder in the middle of change;
///  2. the staged files are renamed into DIR, the earlier run's others removed;
///  3. the last file is written, then the manifest becomes the new run's.
/// Two processes writing into one folder take turns: the folder is locked (flock(2) on its
/// descriptor, released when the process ends, however it ends) from construction to
/// destruction. Not copyable; one thread uses it.
class OutputFolder {
 public:
  /// The files a Commit() wrote (sorted, the last file too) and those of the earlier run that
  /// it removed (sorted).
  struct Committed {
    std::vector<std::string> files;
    std::vector<std::string> removed;
  };

  /// Creates `dir` and its parents when missing, locks it, and makes an empty staging folder (a
  /// crash's leftover removed first). @throws WriteError "cannot create the output directory
  /// DIR: ..." when dir is a file or cannot be made, "cannot lock ...", "cannot create ...".
  explicit OutputFolder(std::filesystem::path dir);
  /// Removes the staging folder (and what is in it) unless Commit() finished.
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

  const std::filesystem::path& dir() const { return dir_; }
  /// Where a run's files go before Commit(): a program may write there directly (the figures);
  /// every regular file in it when Commit() is called is one of the run's files.
  const std::filesystem::path& staging() const { return staging_; }

  /// Stages `text` as the file `name` (WriteFileAtomically into staging()).
  /// @throws std::invalid_argument when `name` is not a plain file name (PlainFileName());
  /// WriteError.
  void Write(const std::string& name, const std::string& text);

  /// Moves the staged files into dir() as described above, the file `last_name` last, with the
  /// text that `last_text` makes from the sorted names of the other files (summary.json's
  /// "files"). @throws WriteError naming the path; before the earlier last file is removed,
  /// dir() is as it was. At most once.
  Committed Commit(const std::string& last_name,
                   const std::function<std::string(const std::vector<std::string>& others)>& last_text);

  /// `text` (a warning) with every mention of the staging folder replaced by dir(): the files
  /// end up there, and the staging folder is gone after Commit().
  std::string Unstaged(std::string text) const;

  /// A name a folder's manifest may hold: a plain file name, nothing that leads out of the
  /// folder ("", ".", "..", a slash or a NUL are refused).
  static bool PlainFileName(const std::string& name);

 private:
  std::set<std::string> Staged() const;
  std::set<std::string> ReadManifest() const;
  void WriteManifest(const std::set<std::string>& names) const;
  void RemoveEarlier(const std::set<std::string>& earlier, const std::set<std::string>& written,
                     const std::string& last_name, Committed* committed) const;

  std::filesystem::path dir_, staging_;
  int lock_fd_ = -1;
  bool committed_ = false;
};

}  // namespace sdre
