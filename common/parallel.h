#pragma once
// Row-parallel loops for the per-pixel stages. Threads are started per call and joined, never
// left spinning: OpenMP's default busy-wait stole the rasteriser's cores (llvmpipe renders on the
// same CPUs) and cost 20 % of the frame rate. Results never depend on the thread count.

#include <algorithm>
#include <thread>
#include <vector>

namespace crowdbench {

/// Calls fn(begin_row, end_row) on contiguous slices of [0, rows), one slice per hardware
/// thread (the calling thread takes the first).
template <typename Fn>
void ParallelRows(int rows, Fn&& fn) {
  const int threads =
      std::clamp(static_cast<int>(std::thread::hardware_concurrency()), 1, std::max(1, rows / 16));
  if (threads <= 1) {
    fn(0, rows);
    return;
  }
  std::vector<std::thread> pool;
  const int chunk = (rows + threads - 1) / threads;
  for (int t = 1; t < threads; ++t) {
    const int b = t * chunk, e = std::min(rows, b + chunk);
    if (b < e) pool.emplace_back([&fn, b, e] { fn(b, e); });
  }
  fn(0, std::min(rows, chunk));
  for (auto& th : pool) th.join();
}

/// For ParallelRows over an image whose cost per row varies (sky above, people below): the
/// image row of slot v in [0, rows), so that each contiguous slice takes rows from both halves
/// (v = 0, 1, 2, 3 … → rows 0, h/2, 1, h/2 + 1 …).
inline int InterleavedRow(int v, int rows) { return v / 2 + (v % 2) * ((rows + 1) / 2); }

/// ParallelRows with the thread count given by the caller (stages that run beside the renderer
/// take a fixed share of a small machine): fn(chunk, begin, end) on contiguous slices of [0, n),
/// the calling thread takes chunk 0. Callers write only to their own slice or per-chunk state,
/// so results never depend on the thread count.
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

}  // namespace crowdbench
