#include <sdre/io/output.hpp>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <string>

namespace sdre {
namespace {

namespace fs = std::filesystem;

constexpr const char* kManifest = ".sdre-manifest";
constexpr const char* kStaging = ".sdre-staging";

std::string ErrnoText(int error) { return std::strerror(error); }

/// close(2) that reports its error (a write-back error of NFS shows only here).
int CloseReporting(int fd) {
  const int r = close(fd);
  return r == 0 || errno == EINTR ? 0 : errno;
}

/// fsync(2) of an open descriptor, retried on EINTR; 0 or the errno. EINVAL (a file system
/// that cannot sync this kind of file, as some do for directories) counts as done: there is
/// nothing more to do about it.
int Sync(int fd) {
  while (fsync(fd) != 0) {
    if (errno == EINTR) continue;
    return errno == EINVAL ? 0 : errno;
  }
  return 0;
}

/// A temporary name next to `path` that no other writer uses: the process id and a counter of
/// this process (the file is created exclusively, so a leftover of a dead process is skipped).
fs::path TemporaryName(const fs::path& path) {
  static std::atomic<unsigned long> counter{0};
  return path.parent_path() /
         (path.filename().string() + "." + std::to_string(getpid()) + "." + std::to_string(counter.fetch_add(1)) + ".tmp");
}

/// Creates a fresh temporary next to `path`; its descriptor, or throws.
int CreateTemporary(const fs::path& path, fs::path* tmp) {
  for (int attempt = 0; attempt < 100; ++attempt) {
    *tmp = TemporaryName(path);
    const int fd = open(tmp->c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0) return fd;
    if (errno != EEXIST) throw WriteError("cannot write " + path.string() + ": " + ErrnoText(errno));
  }
  throw WriteError("cannot write " + path.string() + ": no free temporary name beside it");
}

/// Writes all of `text`; 0 or the errno (ENOSPC for a full disk).
int WriteAll(int fd, const std::string& text) {
  const char* at = text.data();
  std::size_t left = text.size();
  while (left > 0) {
    const ssize_t n = write(fd, at, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    at += n;
    left -= static_cast<std::size_t>(n);
  }
  return 0;
}

fs::path DirectoryOf(const fs::path& path) {
  const fs::path parent = path.parent_path();
  return parent.empty() ? fs::path(".") : parent;
}

void Remove(const fs::path& path) {
  std::error_code ec;
  fs::remove(path, ec);
  if (ec) throw WriteError("cannot remove " + path.string() + ": " + ec.message());
}

}  // namespace

void SyncDirectory(const fs::path& dir) {
  const int fd = open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) throw WriteError("cannot sync the directory " + dir.string() + ": " + ErrnoText(errno));
  const int error = Sync(fd);
  close(fd);
  if (error != 0) throw WriteError("cannot sync the directory " + dir.string() + ": " + ErrnoText(error));
}

void WriteFileAtomically(const fs::path& path, const std::string& text) {
  fs::path tmp;
  const int fd = CreateTemporary(path, &tmp);
  int error = WriteAll(fd, text);
  if (error == 0) error = Sync(fd);
  const int closed = CloseReporting(fd);
  if (error == 0) error = closed;
  if (error == 0 && rename(tmp.c_str(), path.c_str()) != 0) {
    const int why = errno;
    unlink(tmp.c_str());
    throw WriteError("cannot rename " + tmp.string() + " to " + path.string() + ": " + ErrnoText(why));
  }
  if (error != 0) {
    unlink(tmp.c_str());
    throw WriteError("cannot write " + path.string() + ": " + ErrnoText(error));
  }
  SyncDirectory(DirectoryOf(path));
}

void ReplaceFileAtomically(const fs::path& written, const fs::path& target) {
  const int fd = open(written.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw WriteError("cannot sync " + written.string() + ": " + ErrnoText(errno));
  const int error = Sync(fd);
  close(fd);
  if (error != 0) throw WriteError("cannot sync " + written.string() + ": " + ErrnoText(error));
  if (rename(written.c_str(), target.c_str()) != 0)
    throw WriteError("cannot rename " + written.string() + " to " + target.string() + ": " + ErrnoText(errno));
  SyncDirectory(DirectoryOf(target));
}

std::string OutputFolder::Unstaged(std::string text) const {
  const std::string from = staging_.string(), to = dir_.string();
  for (std::size_t at = 0; (at = text.find(from, at)) != std::string::npos; at += to.size()) text.replace(at, from.size(), to);
  return text;
}

bool OutputFolder::PlainFileName(const std::string& name) {
  return !name.empty() && name != "." && name != ".." && name.find('/') == std::string::npos &&
         name.find('\0') == std::string::npos;
}

OutputFolder::OutputFolder(fs::path dir) : dir_(std::move(dir)), staging_(dir_ / kStaging) {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) throw WriteError("cannot create the output directory " + dir_.string() + ": " + ec.message());
  // The lock on the folder itself: no file of its own, and the kernel drops it with the process.
  lock_fd_ = open(dir_.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (lock_fd_ < 0) throw WriteError("cannot open the output directory " + dir_.string() + ": " + ErrnoText(errno));
  while (flock(lock_fd_, LOCK_EX) != 0)
    if (errno != EINTR) {
      const int error = errno;
      close(lock_fd_);
      throw WriteError("cannot lock the output directory " + dir_.string() + ": " + ErrnoText(error));
    }
  fs::remove_all(staging_, ec);
  if (!ec) fs::create_directory(staging_, ec);
  if (ec) {
    close(lock_fd_);
    throw WriteError("cannot create " + staging_.string() + ": " + ec.message());
  }
}

OutputFolder::~OutputFolder() {
  std::error_code ec;
  if (!committed_) fs::remove_all(staging_, ec);
  close(lock_fd_);
}

void OutputFolder::Write(const std::string& name, const std::string& text) {
  if (!PlainFileName(name)) throw std::invalid_argument("OutputFolder: '" + name + "' is not a plain file name");
  WriteFileAtomically(staging_ / name, text);
}

std::set<std::string> OutputFolder::Staged() const {
  std::set<std::string> names;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(staging_, ec))
    if (e.is_regular_file()) names.insert(e.path().filename().string());
  if (ec) throw WriteError("cannot list " + staging_.string() + ": " + ec.message());
  return names;
}

std::set<std::string> OutputFolder::ReadManifest() const {
  std::set<std::string> names;
  std::ifstream in(dir_ / kManifest);
  for (std::string line; std::getline(in, line);)
    if (PlainFileName(line)) names.insert(line);
  return names;
}

void OutputFolder::WriteManifest(const std::set<std::string>& names) const {
  std::string text;
  for (const std::string& n : names) text += n + "\n";
  WriteFileAtomically(dir_ / kManifest, text);
}

void OutputFolder::RemoveEarlier(const std::set<std::string>& earlier, const std::set<std::string>& written,
                                 const std::string& last_name, Committed* committed) const {
  std::error_code ec;
  for (const std::string& name : earlier) {
    if (written.count(name) != 0 || name == last_name || name == kManifest) continue;
    const fs::path old = dir_ / name;
    // Only a regular file: a folder or a link the user put under that name is theirs.
    if (fs::is_regular_file(fs::symlink_status(old, ec))) {
      Remove(old);
      committed->removed.push_back(name);
    }
  }
}

OutputFolder::Committed OutputFolder::Commit(
    const std::string& last_name, const std::function<std::string(const std::vector<std::string>&)>& last_text) {
  if (committed_) throw std::logic_error("OutputFolder::Commit: called twice");
  if (!PlainFileName(last_name)) throw std::invalid_argument("OutputFolder: '" + last_name + "' is not a plain file name");
  std::set<std::string> written = Staged();
  written.erase(last_name);
  const std::string last = last_text(std::vector<std::string>(written.begin(), written.end()));
  // 1. No last file while the files change; the manifest names both runs' files.
  const std::set<std::string> earlier = ReadManifest();
  std::error_code ec;
  if (fs::exists(dir_ / last_name, ec)) Remove(dir_ / last_name);
  std::set<std::string> both = earlier;
  both.insert(written.begin(), written.end());
  both.insert(last_name);
  WriteManifest(both);
  // 2. The new files in (each synced when it was staged), the earlier run's others out.
  for (const std::string& name : written)
    if (rename((staging_ / name).c_str(), (dir_ / name).c_str()) != 0)
      throw WriteError("cannot rename " + (staging_ / name).string() + " to " + (dir_ / name).string() + ": " +
                       ErrnoText(errno));
  Committed committed;
  RemoveEarlier(earlier, written, last_name, &committed);
  SyncDirectory(dir_);
  // 3. The last file: when it is there, it describes the files that are.
  WriteFileAtomically(dir_ / last_name, last);
  written.insert(last_name);
  WriteManifest(written);
  committed_ = true;
  fs::remove_all(staging_, ec);
  committed.files.assign(written.begin(), written.end());
  return committed;
}

}  // namespace sdre
