#pragma once
#include <functional>

namespace sphmap {

/// Calls body(begin, end) over [0, count) in chunks of at least minChunk items on up to
/// `threads` threads (0 = all cores). Chunks are fixed by count and minChunk alone, so results
/// that are reduced per chunk in chunk order do not depend on the thread count.
void parallelFor(int count, int minChunk, int threads, const std::function<void(int, int)>& body);

/// The number of threads `threads` = 0 means.
int defaultThreadCount();

} // namespace sphmap
