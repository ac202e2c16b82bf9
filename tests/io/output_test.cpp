// The atomic file writer and the output folder (sdre/io/output.hpp): what a failed write leaves,
// that the data and the rename reach the disk (fsync of the file and of its directory), and which
// files a folder's next run replaces.
#include <sdre/io/output.hpp>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

// Every fsync(2) of the process, recorded while a test asks (the file's type and inode), then
// done. The library calls the C library's fsync; this definition in the test program takes its
// place and forwards to the system call, so nothing but the record changes.
namespace {
struct Synced {
  bool directory;
  ino_t inode;
};
std::mutex g_synced_mutex;
bool g_recording = false;
std::vector<Synced> g_synced;
}  // namespace

extern "C" int fsync(int fd) {
  {
    const std::lock_guard<std::mutex> lock(g_synced_mutex);
    struct stat st {};
    if (g_recording && fstat(fd, &st) == 0) g_synced.push_back({S_ISDIR(st.st_mode), st.st_ino});
  }
  return static_cast<int>(syscall(SYS_fsync, fd));
}

namespace {

using sdre::OutputFolder;
using sdre::WriteError;
using sdre::WriteFileAtomically;
using ::testing::HasSubstr;

class TempDir {
 public:
  TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "sdre_output_test_XXXXXX").string();
    if (mkdtemp(tmpl.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    fs::permissions(path_, fs::perms::owner_all, fs::perm_options::add, ec);
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

std::string ReadFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::set<std::string> Listing(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

ino_t InodeOf(const fs::path& p) {
  struct stat st {};
  return stat(p.c_str(), &st) == 0 ? st.st_ino : 0;
}

TEST(WriteFileAtomically, SyncsTheFileAndItsDirectory) {
  TempDir tmp;
  const fs::path path = tmp.path() / "summary.json";
  {
    const std::lock_guard<std::mutex> lock(g_synced_mutex);
    g_synced.clear();
    g_recording = true;
  }
  WriteFileAtomically(path, "{}\n");
  std::vector<Synced> synced;
  {
    const std::lock_guard<std::mutex> lock(g_synced_mutex);
    g_recording = false;
    synced = g_synced;
  }
  EXPECT_EQ(ReadFile(path), "{}\n");
  // The file that now is at the path (the temporary, renamed) was synced before the rename, and
  // the directory after it.
  bool file = false, directory = false;
  for (const Synced& s : synced) {
    file = file || (!s.directory && s.inode == InodeOf(path));
    directory = directory || (s.directory && s.inode == InodeOf(tmp.path()) && file);
  }
  EXPECT_TRUE(file) << "the data were not synced";
  EXPECT_TRUE(directory) << "the directory was not synced after the file";
}

TEST(WriteFileAtomically, ReplacesTheFileAndLeavesNoTemporary) {
  TempDir tmp;
  const fs::path path = tmp.path() / "data.csv";
  WriteFileAtomically(path, "old\n");
  WriteFileAtomically(path, "new\n");
  EXPECT_EQ(ReadFile(path), "new\n");
  EXPECT_EQ(Listing(tmp.path()), std::set<std::string>{"data.csv"});
}

TEST(WriteFileAtomically, NeverReplacesAFileThatIsNotItsTarget) {
  // The temporary has a name of its own: a file the user named like "<target>.tmp" is theirs.
  TempDir tmp;
  const fs::path path = tmp.path() / "summary.json";
  { std::ofstream(tmp.path() / "summary.json.tmp") << "the user's\n"; }
  WriteFileAtomically(path, "{}\n");
  EXPECT_EQ(ReadFile(tmp.path() / "summary.json.tmp"), "the user's\n");
  EXPECT_EQ(Listing(tmp.path()), (std::set<std::string>{"summary.json", "summary.json.tmp"}));
}

TEST(WriteFileAtomically, AFailedRenameLeavesTheTargetAndNoTemporary) {
  TempDir tmp;
  const fs::path target = tmp.path() / "taken";
  fs::create_directory(target);  // rename(2) of a file over a directory fails (EISDIR)
  { std::ofstream(target / "inside") << "kept\n"; }
  try {
    WriteFileAtomically(target, "text\n");
    ADD_FAILURE() << "expected WriteError";
  } catch (const WriteError& e) {
    EXPECT_THAT(e.what(), HasSubstr(target.string()));
    EXPECT_THAT(e.what(), HasSubstr("directory"));  // strerror(EISDIR): "Is a directory"
  }
  EXPECT_EQ(Listing(tmp.path()), std::set<std::string>{"taken"});
  EXPECT_EQ(ReadFile(target / "inside"), "kept\n");
}

TEST(WriteFileAtomically, AWriteThatRunsOutOfSpaceLeavesTheOldFileAndNoTemporary) {
  // A full disk, as the process sees it: RLIMIT_FSIZE makes write(2) fail with EFBIG past 4 KiB
  // (root too). In a child process, so that the limit is its own.
  TempDir tmp;
  const fs::path path = tmp.path() / "sweep.csv";
  WriteFileAtomically(path, "the old file\n");
  const fs::path message = tmp.path().parent_path() / (tmp.path().filename().string() + ".message");
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    signal(SIGXFSZ, SIG_IGN);
    const rlimit limit{4096, 4096};
    setrlimit(RLIMIT_FSIZE, &limit);
    try {
      WriteFileAtomically(path, std::string(1 << 20, 'x'));
    } catch (const WriteError& e) {
      std::ofstream(message) << e.what();
      _exit(3);
    }
    _exit(0);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 3) << "expected WriteError";
  const std::string what = ReadFile(message);
  fs::remove(message);
  EXPECT_THAT(what, HasSubstr("cannot write " + path.string()));
  EXPECT_THAT(what, HasSubstr("too large"));  // strerror(EFBIG): "File too large"
  EXPECT_EQ(ReadFile(path), "the old file\n");
  EXPECT_EQ(Listing(tmp.path()), std::set<std::string>{"sweep.csv"});
}

TEST(WriteFileAtomically, AReadOnlyDirectoryLeavesTheOldFile) {
  if (geteuid() == 0) GTEST_SKIP() << "root writes into a read-only directory (the out-of-space test covers root)";
  TempDir tmp;
  const fs::path path = tmp.path() / "summary.json";
  WriteFileAtomically(path, "old\n");
  fs::permissions(tmp.path(), fs::perms::owner_read | fs::perms::owner_exec);
  EXPECT_THROW(WriteFileAtomically(path, "new\n"), WriteError);
  fs::permissions(tmp.path(), fs::perms::owner_all);
  EXPECT_EQ(ReadFile(path), "old\n");
  EXPECT_EQ(Listing(tmp.path()), std::set<std::string>{"summary.json"});
}

TEST(WriteFileAtomically, AMissingDirectoryIsAnErrorNamingThePath) {
  TempDir tmp;
  const fs::path path = tmp.path() / "no" / "such" / "file.csv";
  try {
    WriteFileAtomically(path, "x");
    ADD_FAILURE() << "expected WriteError";
  } catch (const WriteError& e) {
    EXPECT_THAT(e.what(), HasSubstr("cannot write " + path.string() + ": No such file or directory"));
  }
}

// A folder after a run that wrote `files` (through an OutputFolder), "summary.json" last with
// the list of the others.
OutputFolder::Committed RunInto(const fs::path& dir, const std::vector<std::string>& files) {
  OutputFolder folder(dir);
  for (const std::string& f : files) folder.Write(f, f + " of this run\n");
  return folder.Commit("summary.json", [](const std::vector<std::string>& others) {
    std::string text;
    for (const std::string& o : others) text += o + "\n";
    return text;
  });
}

TEST(OutputFolder, ReplacesTheEarlierRunsFilesOnly) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "out";
  const OutputFolder::Committed one = RunInto(dir, {"a.csv", "b.csv"});
  EXPECT_EQ(one.files, (std::vector<std::string>{"a.csv", "b.csv", "summary.json"}));
  EXPECT_TRUE(one.removed.empty());
  EXPECT_EQ(ReadFile(dir / "summary.json"), "a.csv\nb.csv\n");
  { std::ofstream(dir / "notes.txt") << "the user's\n"; }
  fs::create_directory(dir / "plots");

  const OutputFolder::Committed two = RunInto(dir, {"b.csv", "c.csv"});
  EXPECT_EQ(two.removed, std::vector<std::string>{"a.csv"});
  EXPECT_EQ(Listing(dir), (std::set<std::string>{".sdre-manifest", "b.csv", "c.csv", "notes.txt", "plots", "summary.json"}));
  EXPECT_EQ(ReadFile(dir / "b.csv"), "b.csv of this run\n");
  EXPECT_EQ(ReadFile(dir / "notes.txt"), "the user's\n");
  EXPECT_EQ(ReadFile(dir / ".sdre-manifest"), "b.csv\nc.csv\nsummary.json\n");
}

TEST(OutputFolder, TheManifestNeverLeadsOutOfTheFolderNorRemovesAFolder) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "out";
  RunInto(dir, {"a.csv"});
  { std::ofstream(tmp.path() / "outside.csv") << "not in the folder\n"; }
  fs::create_directory(dir / "kept_dir");
  { std::ofstream(dir / ".sdre-manifest") << "a.csv\n../outside.csv\nkept_dir\n/etc/passwd\n\nsummary.json\n"; }
  const OutputFolder::Committed two = RunInto(dir, {"b.csv"});
  EXPECT_EQ(two.removed, std::vector<std::string>{"a.csv"});
  EXPECT_TRUE(fs::exists(tmp.path() / "outside.csv"));
  EXPECT_TRUE(fs::is_directory(dir / "kept_dir"));
}

TEST(OutputFolder, NothingReachesTheFolderBeforeCommit) {
  TempDir tmp;
  const fs::path dir = tmp.path() / "out";
  RunInto(dir, {"a.csv"});
  const std::set<std::string> before = Listing(dir);
  {
    OutputFolder folder(dir);
    folder.Write("b.csv", "staged\n");
    EXPECT_TRUE(fs::exists(folder.staging() / "b.csv"));
    EXPECT_EQ(Listing(dir), (std::set<std::string>{".sdre-manifest", ".sdre-staging", "a.csv", "summary.json"}));
  }  // no Commit: an error on the way
  EXPECT_EQ(Listing(dir), before);
  EXPECT_EQ(ReadFile(dir / "a.csv"), "a.csv of this run\n");
}

TEST(OutputFolder, APathThatIsAFileIsRefusedNamingIt) {
  TempDir tmp;
  const fs::path file = tmp.path() / "a_file";
  { std::ofstream(file) << "mine\n"; }
  for (const fs::path& dir : {file, file / "sub"}) {
    try {
      OutputFolder folder(dir);
      ADD_FAILURE() << "expected WriteError for " << dir;
    } catch (const WriteError& e) {
      EXPECT_THAT(e.what(), HasSubstr("cannot create the output directory " + dir.string() + ": "));
    }
  }
  EXPECT_EQ(ReadFile(file), "mine\n");
}

TEST(OutputFolder, RefusesANameThatIsNotAPlainFileName) {
  TempDir tmp;
  OutputFolder folder(tmp.path() / "out");
  for (const char* name : {"", ".", "..", "../x", "a/b"}) EXPECT_THROW(folder.Write(name, "x"), std::invalid_argument) << name;
  EXPECT_TRUE(OutputFolder::PlainFileName("sdre.csv"));
}

TEST(OutputFolder, SaysTheFolderWhereTheStagingFolderWas) {
  TempDir tmp;
  OutputFolder folder(tmp.path() / "out");
  EXPECT_EQ(folder.Unstaged("the data are in " + folder.staging().string() + "; " + folder.staging().string()),
            "the data are in " + folder.dir().string() + "; " + folder.dir().string());
}

}  // namespace
