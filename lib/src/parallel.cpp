#include "sphmap/parallel.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <thread>

namespace sphmap {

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
    tbb::task_arena arena(nThreads);
    arena.execute([&] {
        tbb::parallel_for(tbb::blocked_range<int>(0, chunks, 1), [&](const tbb::blocked_range<int>& r) {
            for (int c = r.begin(); c < r.end(); ++c) body(c * minChunk, std::min(count, (c + 1) * minChunk));
        }, tbb::simple_partitioner());
    });
}

} // namespace sphmap
