#include <sdre/io/input_file.hpp>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>

namespace sdre {
namespace {

namespace fs = std::filesystem;

// A size in bytes as a person reads it: "12345 bytes" or "70.0 MiB (73400320 bytes)".
std::string ShowBytes(std::uintmax_t bytes) {
  if (bytes < (std::uintmax_t{1} << 20)) return std::to_string(bytes) + " bytes";
  char mib[32];
  std::snprintf(mib, sizeof mib, "%.1f MiB", static_cast<double>(bytes) / (1 << 20));
  return std::string(mib) + " (" + std::to_string(bytes) + " bytes)";
}

// What a non-regular file is, for the message.
std::string KindOf(const fs::file_status& st) {
  switch (st.type()) {
    case fs::file_type::character: return "a character device";
    case fs::file_type::block: return "a block device";
    case fs::file_type::fifo: return "a FIFO (named pipe)";
    case fs::file_type::socket: return "a socket";
    default: return "a special file";
  }
}

}  // namespace

std::string ReadInputFile(const fs::path& path, std::string_view what, std::uintmax_t max_bytes) {
  const std::string name = path.string();
  const std::string kind(what);
  auto fail = [&](const std::string& why) { throw std::invalid_argument(name + ": " + why); };
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);  // follows symbolic links
  if (st.type() == fs::file_type::not_found) fail("cannot be read: no such file");
  if (ec) fail("cannot be read: " + ec.message());
  if (fs::is_directory(st)) fail("is a directory, not a " + kind);
  if (!fs::is_regular_file(st))
    fail("is " + KindOf(st) + ", not a " + kind + ": only regular files are read (a device or a pipe has no size to "
         "check and may never end)");
  const std::string limit = "more than the limit of " + ShowBytes(max_bytes) + " for an input file";
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) fail("cannot be read: " + ec.message());
  if (size > max_bytes) fail("is " + ShowBytes(size) + ", " + limit);
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(std::string("cannot be read: ") + std::strerror(errno));
  // Read in chunks up to one byte past the limit rather than trust the size: a file may grow.
  std::string text;
  text.reserve(static_cast<std::size_t>(size));
  char chunk[1 << 16];
  while (in.read(chunk, sizeof chunk) || in.gcount() > 0) {
    text.append(chunk, static_cast<std::size_t>(in.gcount()));
    if (text.size() > max_bytes) fail("grew past " + ShowBytes(max_bytes) + " while being read: " + limit);
  }
  if (in.bad()) fail("cannot be read: a read error");
  return text;
}

}  // namespace sdre
