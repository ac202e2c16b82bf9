#pragma once
/// @file
/// Reading an input file whole: the one place where the tool and the library open what a user
/// names (a scenario's TOML, `sdre care`'s JSON, `sdre learn`'s CSV log, `sdre sweep`'s and
/// `sdre.sweep`'s scenario), so that every input gets the same checks and the same messages.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace sdre {

/// The largest input file read, in bytes: 64 MiB. Far above any input the tool can use in
/// reasonable time (a dense n = 1000 CARE problem in JSON is 10 MB, a 100-state scenario
/// 0.1 MB), and low enough that the text and what is parsed from it stay well within the 1 GiB
/// that the bad-input contract allows (tests/reproducers/README.md).
inline constexpr std::uintmax_t kMaxInputFileBytes = std::uintmax_t{64} << 20;

/// The contents of the file at `path` (symbolic links followed). `what` names the kind of file in
/// messages ("scenario file", "CARE problem", "log").
///
/// Only regular files are read: a device (/dev/zero, /dev/random), a FIFO or a socket has no size
/// to check before reading and may never end, and a directory is not a file. The size is checked
/// before the read and the read stops one byte past `max_bytes` (a file that grows meanwhile is
/// refused too), so no input makes the process read or allocate more than that.
/// @throws std::invalid_argument "PATH: ..." (one line) when the path does not exist, is a
/// directory or another kind of non-regular file, is larger than max_bytes, or cannot be read.
std::string ReadInputFile(const std::filesystem::path& path, std::string_view what,
                          std::uintmax_t max_bytes = kMaxInputFileBytes);

}  // namespace sdre
