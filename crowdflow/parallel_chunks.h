#pragma once
// ParallelRows (common/parallel.h) with the thread count given by the caller: the crowd stages run
// beside the renderer on a small machine and take a fixed share of it. fn(chunk, begin, end) is
// called on contiguous slices of [0, n), the calling thread takes chunk 0; threads are started
// per call and joined. Callers write only to their own slice (or to per-chunk state), so results
// never depend on the thread count.

#include <algorithm>
#include <thread>
#include <vector>

namespace crowdbench::crowdflow {

/// Number of chunks ParallelChunks(n, threads, …) will use (1 when n is too small to share).
inline int ChunkCount(int n, int threads, int min_per_chunk = 64) {
  return std::clamp(threads, 1, std::max(1, n / std::max(1, min_per_chunk)));
}

template <typename Fn>
void ParallelChunks(int n, int threads, Fn&& fn, int min_per_chunk = 64) {
  const int chunks = ChunkCount(n, threads, min_per_chunk);
  if (chunks <= 1) {
    fn(0, 0, n);
    return;
  }
  const int size = (n + chunks - 1) / chunks;
  std::vector<std::thread> pool;
  for (int c = 1; c < chunks; ++c) {
    const int b = c * size, e = std::min(n, b + size);
    if (b < e) pool.emplace_back([&fn, c, b, e] { fn(c, b, e); });
  }
  fn(0, 0, std::min(n, size));
  for (auto& t : pool) t.join();
}

}  // namespace crowdbench::crowdflow
