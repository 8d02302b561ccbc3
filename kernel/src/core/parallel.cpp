#include "semap/core/parallel.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <memory>
#include <mutex>
#include <thread>

#include "semap/core/error.hpp"

namespace semap::parallel {
namespace {
struct ArenaState {
  std::mutex mutex;
  int threads = 0;  // 0 = not set: all cores
  std::unique_ptr<tbb::task_arena> arena;
};
ArenaState& state() {
  static ArenaState s;
  return s;
}
tbb::task_arena& arena() {
  auto& s = state();
  std::lock_guard<std::mutex> lock(s.mutex);
  if (!s.arena) {
    int n = s.threads > 0 ? s.threads : tbb::this_task_arena::max_concurrency();
    s.arena = std::make_unique<tbb::task_arena>(n);
  }
  return *s.arena;
}
}  // namespace

void setThreads(int n) {
  if (n < 0) throw InputError("--threads must be >= 0 (0 = all cores), got " + std::to_string(n));
  auto& s = state();
  std::lock_guard<std::mutex> lock(s.mutex);
  s.threads = n;
  s.arena.reset();
}

int threads() {
  auto& s = state();
  std::lock_guard<std::mutex> lock(s.mutex);
  if (s.threads > 0) return s.threads;
  return std::max(1, tbb::this_task_arena::max_concurrency());
}

void forEach(size_t begin, size_t end, const std::function<void(size_t)>& body) {
  if (begin >= end) return;
  if (serial() || end - begin == 1) {
    for (size_t i = begin; i < end; ++i) body(i);
    return;
  }
  arena().execute([&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(begin, end), [&](const tbb::blocked_range<size_t>& r) {
      for (size_t i = r.begin(); i != r.end(); ++i) body(i);
    });
  });
}

void run(const std::function<void()>& f) {
  // Always inside the arena: with --threads 1 it has one slot, so TBB
  // algorithms used by f run serially too.
  arena().execute(f);
}

}  // namespace semap::parallel
