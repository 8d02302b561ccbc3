#pragma once
/// @file The one TBB arena of a run, honouring `--threads N` (1 = serial).
/// Every parallel loop in semap goes through here, so `--threads 1` runs the
/// same code serially.

#include <cstddef>
#include <functional>

namespace semap::parallel {

/// Sets the number of worker threads for all later parallel work; 0 = all cores.
void setThreads(int threads);
/// The number of threads parallel work uses now (>= 1).
int threads();
/// True when --threads 1: parallel algorithms must take their serial path.
inline bool serial() { return threads() == 1; }

/// Calls body(i) for i in [begin, end) inside the kernel's arena; serially
/// when threads() == 1. Exceptions from body are re-thrown on the caller.
void forEach(size_t begin, size_t end, const std::function<void(size_t)>& body);

/// Runs f inside the kernel's arena (for code that uses TBB algorithms directly).
void run(const std::function<void()>& f);

}  // namespace semap::parallel
