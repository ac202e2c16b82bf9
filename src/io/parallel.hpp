#pragma once
// The one thread pool of io: the sweep's points and the figures' gnuplots.

#include <cstddef>
#include <functional>

namespace sdre::detail {

/// The number of threads for `tasks` tasks when `requested` are asked for (0: one per core):
/// at least 1, at most max(tasks, 1).
int WorkerCount(int requested, std::size_t tasks);

/// Calls task(k) once for each k in 0 .. count - 1, on `threads` threads (the caller's one of
/// them; 1: all on the caller), each taking the next index from one counter, so the indices
/// start in increasing order. What a task writes must be its own (slot k of a vector): which
/// thread runs k is not determined. When a task throws, no index is handed out after it; once
/// every thread has stopped, the exception of the lowest index that threw is rethrown.
void ParallelFor(std::size_t count, int threads, const std::function<void(std::size_t)>& task);

}  // namespace sdre::detail
