#include "sphmap/parallel.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <map>
#include <memory>
#include <mutex>
#include <thread>

namespace sphmap {

namespace {

// One arena per thread count, made on first use and kept: with a new arena per call the worker
// joins late under load and gets few of a short call's tiles. Never destroyed (no exit-order
// questions with TBB's own teardown); reachable from a static, so not a leak to LSan.
tbb::task_arena& arenaFor(int threads) {
    static std::mutex mutex;
    static auto* arenas = new std::map<int, std::unique_ptr<tbb::task_arena>>;
    std::lock_guard<std::mutex> lock(mutex);
    auto& arena = (*arenas)[threads];
    if (!arena) {
        arena = std::make_unique<tbb::task_arena>(threads);
        arena->initialize();
    }
    return *arena;
}

} // namespace

int defaultThreadCount() { return std::max(1, int(std::thread::hardware_concurrency())); }

void parallelFor(int count, int minChunk, int threads, const std::function<void(int, int)>& body) {
    if (count <= 0) return;
    minChunk = std::max(1, minChunk);
    const int nThreads = threads > 0 ? threads : defaultThreadCount();
    const int chunks = (count + minChunk - 1) / minChunk;
    if (nThreads == 1 || chunks == 1) {
        for (int c = 0; c < chunks; ++c) body(c * minChunk, std::min(count, (c + 1) * minChunk));
        return;
    }
    arenaFor(nThreads).execute([&] {
        tbb::parallel_for(tbb::blocked_range<int>(0, chunks, 1), [&](const tbb::blocked_range<int>& r) {
            for (int c = r.begin(); c < r.end(); ++c) body(c * minChunk, std::min(count, (c + 1) * minChunk));
        }, tbb::simple_partitioner());
    });
}

} // namespace sphmap
