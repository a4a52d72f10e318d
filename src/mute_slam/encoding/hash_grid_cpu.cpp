// Multi-resolution hash grid (Instant-NGP) for P sub-grids of dimension D whose outputs are summed:
// the tri-plane encoder is P=3, D=2 and the 3-D grid ablation P=1, D=3.
//
// Layout (shared with mute_slam/encoding/layout.py, which is the specification):
//   table  (P, E, F) float32: level l occupies rows [offset[l], offset[l] + size[l]) of every sub-grid.
//   coords (N, P, D) float32: normalised coordinates in [0, 1]; a point with any coordinate outside (on any
//   sub-grid: for the tri-plane, a point outside the box) gets zeros and no gradient.
//   level l has R = resolution[l] vertices per axis; x = u * (R - 1), cell = clamp(floor(x), 0, R - 2).
//   dense levels (R^D <= size) index i + R j + R^2 k; hashed ones (i ^ j*2654435761 ^ k*805459861) mod size
//   in uint32 arithmetic.
//   out    (N, L * F), level-major.
// Several tables (the TSDF and colour tables of a sub-map) can share one call: their points, corners and
// weights are the same, so each corner is computed once and read from every table.
//
// Forward and the table gradient run level-major (one level's rows stay in cache); each (level, sub-grid)
// job of the table gradient owns a disjoint slice of the gradient, so no atomics are needed. The point
// gradient runs level-major inside chunks of points that each thread owns, so its sums do not depend on the
// thread count. Where both gradients are needed (mapping with poses) one pass serves both (fused_backward_impl).
// Every pass tests each point's coordinates once (inside_mask), not once per level.
// The table gradient can also come back row-sparse (RowSparse): only the rows the points touched, in row order,
// with the same sums as the dense gradient; mapping's lazy Adam then updates those rows alone, so no float pass
// goes over a whole table (no zero fill, no full-table optimiser step; one byte per row marks the touched ones).
#include <torch/extension.h>
#include <omp.h>
#include <xmmintrin.h>
#include <pmmintrin.h>
#include <algorithm>
#include <array>
#include <cmath>
#include <type_traits>
#include <vector>

namespace {

constexpr int64_t kChunk = 2048;

inline void flush_denormals() {
  // FTZ and DAZ are per-thread; set them in every OpenMP worker (see cpu-performance notes).
  _mm_setcsr(_mm_getcsr() | 0x8040);
}

struct Level {
  int64_t resolution;
  int64_t offset;
  int64_t size;
  bool hashed;
};

// Corner indices and weights of one point in one level; the point is inside [0,1]^D (see inside()).
template <int D>
inline void corners(const float* u, const Level& lv, int64_t* index, float* weight, float* frac) {
  int64_t cell[D];
  for (int d = 0; d < D; ++d) {
    const float x = u[d] * static_cast<float>(lv.resolution - 1);
    int64_t c = static_cast<int64_t>(x);  // x >= 0 here, so truncation is floor (and no libm call)
    c = std::min<int64_t>(std::max<int64_t>(c, 0), lv.resolution - 2);
    cell[d] = c;
    frac[d] = x - static_cast<float>(c);
  }
  constexpr uint32_t primes[3] = {1u, 2654435761u, 805459861u};
  for (int k = 0; k < (1 << D); ++k) {
    float w = 1.f;
    int64_t dense = 0, stride = 1;
    uint32_t hash = 0;
    for (int d = 0; d < D; ++d) {
      const int bit = (k >> d) & 1;
      const int64_t v = cell[d] + bit;
      w *= bit ? frac[d] : 1.f - frac[d];
      dense += v * stride;
      stride *= lv.resolution;
      hash ^= static_cast<uint32_t>(v) * primes[d];
    }
    // Dense indices are in range by construction (the cell is clamped), so only hashes need a modulo.
    index[k] = lv.hashed ? static_cast<int64_t>(hash % static_cast<uint32_t>(lv.size)) : dense;
    weight[k] = w;
  }
}

// grad += dot * d weight_k / d frac: on axis d, the other axes' factors, signed by corner k's bit on axis d.
template <int D>
inline void add_weight_grad(int k, float dot, const float* frac, float* grad) {
  for (int d = 0; d < D; ++d) {
    float dw = ((k >> d) & 1) ? dot : -dot;
    for (int e = 0; e < D; ++e)
      if (e != d) dw *= ((k >> e) & 1) ? frac[e] : 1.f - frac[e];
    grad[d] += dw;
  }
}

// Whether all P * D coordinates of a point are in [0, 1] (NaN is outside).
inline bool inside(const float* u, int64_t PD) {
  for (int64_t i = 0; i < PD; ++i)
    if (!(u[i] >= 0.f && u[i] <= 1.f)) return false;
  return true;
}

// inside() of every point, once: the passes below visit each point once per level (and sub-grid), and the
// NaN-safe comparisons cost about as much as a corner lookup there.
std::vector<char> inside_mask(const float* coords, int64_t N, int64_t PD) {
  std::vector<char> in(N);
#pragma omp parallel for schedule(static)
  for (int64_t n = 0; n < N; ++n) in[n] = inside(coords + n * PD, PD);
  return in;
}

std::vector<Level> make_levels(const torch::Tensor& resolution, const torch::Tensor& offset,
                               const torch::Tensor& size, int D) {
  auto r = resolution.accessor<int64_t, 1>();
  auto o = offset.accessor<int64_t, 1>();
  auto s = size.accessor<int64_t, 1>();
  std::vector<Level> levels(r.size(0));
  for (int64_t l = 0; l < r.size(0); ++l) {
    int64_t dense = 1;
    for (int d = 0; d < D; ++d) dense *= r[l];
    levels[l] = {r[l], o[l], s[l], dense > s[l]};
  }
  return levels;
}

void check_inputs(const torch::Tensor& table, const torch::Tensor& coords) {
  TORCH_CHECK(table.device().is_cpu() && coords.device().is_cpu(), "hash_grid_cpu: CPU tensors only");
  TORCH_CHECK(table.scalar_type() == torch::kFloat32 && coords.scalar_type() == torch::kFloat32,
              "hash_grid_cpu: float32 only");
  TORCH_CHECK(table.dim() == 3 && coords.dim() == 3 && table.size(0) == coords.size(1),
              "hash_grid_cpu: table (P, E, F) and coords (N, P, D) expected");
  const int64_t F = table.size(2), D = coords.size(2);
  TORCH_CHECK(F == 1 || F == 2 || F == 4 || F == 8, "hash_grid_cpu: 1, 2, 4 or 8 features per level");
  TORCH_CHECK(D == 2 || D == 3, "hash_grid_cpu: grids of dimension 2 or 3");
}

// Calls fn(std::integral_constant<int, D>, std::integral_constant<int, F>) so the loops unroll.
template <typename Fn>
void dispatch(int64_t D, int64_t F, Fn&& fn) {
  auto with_f = [&](auto d) {
    switch (F) {
      case 1: fn(d, std::integral_constant<int, 1>{}); break;
      case 2: fn(d, std::integral_constant<int, 2>{}); break;
      case 4: fn(d, std::integral_constant<int, 4>{}); break;
      default: fn(d, std::integral_constant<int, 8>{}); break;
    }
  };
  if (D == 2) with_f(std::integral_constant<int, 2>{});
  else with_f(std::integral_constant<int, 3>{});
}

template <int D, int F>
void forward_impl(const std::vector<const float*>& tables, const float* coords, const std::vector<float*>& outs,
                  int64_t N, int64_t P, int64_t E, const std::vector<Level>& levels) {
  const int64_t L = levels.size(), G = tables.size();
  const int64_t chunks = (N + kChunk - 1) / kChunk;
  const std::vector<char> in = inside_mask(coords, N, P * D);
#pragma omp parallel
  {
    flush_denormals();
#pragma omp for collapse(2) schedule(dynamic)
    for (int64_t l = 0; l < L; ++l) {
      for (int64_t c = 0; c < chunks; ++c) {
        const Level lv = levels[l];
        const int64_t end = std::min(N, (c + 1) * kChunk);
        int64_t index[1 << D];
        float weight[1 << D], frac[D];
        for (int64_t n = c * kChunk; n < end; ++n) {
          float acc[2][F] = {{0.f}};
          for (int64_t p = 0; in[n] && p < P; ++p) {
            corners<D>(coords + (n * P + p) * D, lv, index, weight, frac);
            for (int64_t g = 0; g < G; ++g) {
              const float* base = tables[g] + (p * E + lv.offset) * F;
              for (int k = 0; k < (1 << D); ++k) {
                const float* row = base + index[k] * F;
                for (int f = 0; f < F; ++f) acc[g][f] += weight[k] * row[f];
              }
            }
          }
          for (int64_t g = 0; g < G; ++g) {
            float* o = outs[g] + n * L * F + l * F;
            for (int f = 0; f < F; ++f) o[f] = acc[g][f];
          }
        }
      }
    }
  }
}

// The point gradient: chunks of points in parallel, and inside a chunk level by level (one level's rows stay in
// cache, as in the forward pass) into the chunk's own sums. Each thread writes only its own points and every
// point sums its levels in order, so the result does not depend on the thread count.
template <int D, int F>
void coords_backward_impl(const std::vector<const float*>& grad_outs, const std::vector<const float*>& tables,
                          const float* coords, float* grad_coords, int64_t N, int64_t P, int64_t E,
                          const std::vector<Level>& levels) {
  const int64_t L = levels.size(), G = tables.size();
  const int64_t chunks = (N + kChunk - 1) / kChunk;
#pragma omp parallel
  {
    flush_denormals();
    std::vector<float> sums(kChunk * P * D);
    std::vector<char> in(kChunk);
#pragma omp for schedule(dynamic)
    for (int64_t c = 0; c < chunks; ++c) {
      const int64_t start = c * kChunk, end = std::min(N, start + kChunk);
      std::fill(sums.begin(), sums.end(), 0.f);
      for (int64_t n = start; n < end; ++n) in[n - start] = inside(coords + n * P * D, P * D);
      int64_t index[1 << D];
      float weight[1 << D], frac[D];
      for (int64_t l = 0; l < L; ++l) {
        const Level lv = levels[l];
        const float scale = static_cast<float>(lv.resolution - 1);
        for (int64_t n = start; n < end; ++n) {
          if (!in[n - start]) continue;
          for (int64_t p = 0; p < P; ++p) {
            corners<D>(coords + (n * P + p) * D, lv, index, weight, frac);
            float level_grad[D] = {0.f};
            for (int64_t g = 0; g < G; ++g) {
              const float* go = grad_outs[g] + n * L * F + l * F;
              const float* rows = tables[g] + (p * E + lv.offset) * F;
              for (int k = 0; k < (1 << D); ++k) {
                const float* row = rows + index[k] * F;
                float dot = 0.f;
                for (int f = 0; f < F; ++f) dot += go[f] * row[f];
                add_weight_grad<D>(k, dot, frac, level_grad);
              }
            }
            float* sum = sums.data() + ((n - start) * P + p) * D;
            for (int d = 0; d < D; ++d) sum[d] += scale * level_grad[d];
          }
        }
      }
      std::copy(sums.begin(), sums.begin() + (end - start) * P * D, grad_coords + start * P * D);
    }
  }
}

// Where the table passes add a weighted output gradient: row(g, r) is table g's gradient row r (rows counted
// over (P, E)). A job owns its rows, so neither sink needs atomics.
struct DenseRows {  // the whole (P, E, F) gradient of every table, zero-filled
  const std::vector<float*>& grads;
  int64_t F;
  float* row(int64_t g, int64_t r) { return grads[g] + r * F; }
};

// The row-sparse gradient: sums go to a persistent all-zero scratch gradient per table (the caller's, so no
// zero fill of a whole table per call) and mark the rows they touch; gather() lists the touched rows in row order
// with their sums and zeros them in the scratch again.
struct RowSparse {
  const std::vector<float*>& scratch;  // (P, E, F) per table, null where no gradient is needed
  int64_t F;
  std::vector<char> touched;  // (P * E)

  float* row(int64_t g, int64_t r) {
    touched[r] = 1;
    return scratch[g] + r * F;
  }

  // indices (2, nnz): sub-grid and row of every touched row, ascending; out[g] (nnz, F). ranges: (first row, row
  // count) of every (sub-grid, level), in row order.
  void gather(const std::vector<std::array<int64_t, 2>>& ranges, int64_t E, torch::Tensor& indices,
              std::vector<torch::Tensor>& out) {
    const int64_t R = ranges.size(), G = scratch.size();
    std::vector<int64_t> start(R + 1, 0);
#pragma omp parallel for schedule(dynamic)
    for (int64_t i = 0; i < R; ++i)
      start[i + 1] = std::count(touched.begin() + ranges[i][0], touched.begin() + ranges[i][0] + ranges[i][1], 1);
    for (int64_t i = 0; i < R; ++i) start[i + 1] += start[i];
    const int64_t nnz = start[R];
    indices = torch::empty({2, nnz}, torch::kInt64);
    int64_t* sub_grid = indices.data_ptr<int64_t>();
    int64_t* row_in_grid = sub_grid + nnz;
    std::vector<float*> dst(G, nullptr);
    for (int64_t g = 0; g < G; ++g) {
      out.push_back(scratch[g] ? torch::empty({nnz, F}, torch::kFloat32) : torch::Tensor());
      if (scratch[g]) dst[g] = out.back().data_ptr<float>();
    }
#pragma omp parallel for schedule(dynamic)
    for (int64_t i = 0; i < R; ++i) {
      int64_t at = start[i];
      for (int64_t r = ranges[i][0]; r < ranges[i][0] + ranges[i][1]; ++r) {
        if (!touched[r]) continue;
        sub_grid[at] = r / E;
        row_in_grid[at] = r % E;
        for (int64_t g = 0; g < G; ++g) {
          if (!dst[g]) continue;
          std::copy_n(scratch[g] + r * F, F, dst[g] + at * F);
          std::fill_n(scratch[g] + r * F, F, 0.f);
        }
        ++at;
      }
    }
  }
};

// The table gradient: one (level, sub-grid) job per task, finest levels first (they miss the cache most). A
// job owns a disjoint slice of every table gradient, so the scatter needs no atomics. grad_levels holds each
// table's output gradient level-major, (L, N, F), so a job reads it contiguously.
template <int D, int F, typename Sink>
void table_backward_impl(const std::vector<const float*>& grad_levels, const float* coords, Sink& sink,
                         const std::vector<char>& need, int64_t N, int64_t P, int64_t E,
                         const std::vector<Level>& levels) {
  const int64_t L = levels.size(), G = need.size();
  const std::vector<char> in = inside_mask(coords, N, P * D);
#pragma omp parallel
  {
    flush_denormals();
#pragma omp for schedule(dynamic)
    for (int64_t job = 0; job < L * P; ++job) {
      const int64_t l = L - 1 - job / P, p = job % P;
      const Level lv = levels[l];
      int64_t index[1 << D];
      float weight[1 << D], frac[D];
      for (int64_t n = 0; n < N; ++n) {
        if (!in[n]) continue;
        corners<D>(coords + (n * P + p) * D, lv, index, weight, frac);
        for (int64_t g = 0; g < G; ++g) {
          if (!need[g]) continue;
          const float* go = grad_levels[g] + (l * N + n) * F;
          for (int k = 0; k < (1 << D); ++k) {
            float* row = sink.row(g, p * E + lv.offset + index[k]);
            for (int f = 0; f < F; ++f) row[f] += weight[k] * go[f];
          }
        }
      }
    }
  }
}

// Table and point gradients in one pass, where both are needed (mapping with poses): one job per (sub-grid,
// block of levels), so a job still owns disjoint slices of every table gradient, and it reads each corner row
// once for both gradients (the separate passes compute every corner twice). Levels are dealt to the blocks
// round-robin, so every block gets one of the finest (slowest) levels. A job adds its levels' point gradient
// into its own plane of `partial` (kBlocks, P, N, D); the blocks are summed in order afterwards, so the result
// does not depend on the thread count.
constexpr int64_t kBlocks = 4;

template <int D, int F, typename Sink>
void fused_backward_impl(const std::vector<const float*>& grad_levels, const std::vector<const float*>& tables,
                         const float* coords, Sink& sink, const std::vector<char>& need, float* partial,
                         float* grad_coords, int64_t N, int64_t P, int64_t E, const std::vector<Level>& levels) {
  const int64_t L = levels.size(), G = tables.size();
  const std::vector<char> in = inside_mask(coords, N, P * D);
#pragma omp parallel
  {
    flush_denormals();
#pragma omp for schedule(dynamic)
    for (int64_t job = 0; job < kBlocks * P; ++job) {
      const int64_t b = job / P, p = job % P;
      float* sums = partial + (b * P + p) * N * D;
      int64_t index[1 << D];
      float weight[1 << D], frac[D];
      for (int64_t l = L - 1 - b; l >= 0; l -= kBlocks) {
        const Level lv = levels[l];
        const float scale = static_cast<float>(lv.resolution - 1);
        for (int64_t n = 0; n < N; ++n) {
          if (!in[n]) continue;
          corners<D>(coords + (n * P + p) * D, lv, index, weight, frac);
          float level_grad[D] = {0.f};
          for (int64_t g = 0; g < G; ++g) {
            const float* go = grad_levels[g] + (l * N + n) * F;
            const float* rows = tables[g] + (p * E + lv.offset) * F;
            for (int k = 0; k < (1 << D); ++k) {
              const float* row = rows + index[k] * F;
              float dot = 0.f;
              for (int f = 0; f < F; ++f) dot += go[f] * row[f];
              if (need[g]) {
                float* grad_row = sink.row(g, p * E + lv.offset + index[k]);
                for (int f = 0; f < F; ++f) grad_row[f] += weight[k] * go[f];
              }
              add_weight_grad<D>(k, dot, frac, level_grad);
            }
          }
          float* sum = sums + n * D;
          for (int d = 0; d < D; ++d) sum[d] += scale * level_grad[d];
        }
      }
    }
    // grad_coords (N, P, D): the blocks' sums, added in block order.
#pragma omp for schedule(static)
    for (int64_t n = 0; n < N; ++n)
      for (int64_t p = 0; p < P; ++p)
        for (int d = 0; d < D; ++d) {
          float total = 0.f;
          for (int64_t b = 0; b < kBlocks; ++b) total += partial[((b * P + p) * N + n) * D + d];
          grad_coords[(n * P + p) * D + d] = total;
        }
  }
}

// The output gradient (N, L, F) copied level-major, (L, N, F), for the table pass: chunks of points in
// parallel, each read once in order (torch's strided copy of the transpose runs on one thread).
void level_major(const float* src, float* dst, int64_t N, int64_t L, int64_t F) {
  const int64_t chunks = (N + kChunk - 1) / kChunk;
#pragma omp parallel for schedule(static)
  for (int64_t c = 0; c < chunks; ++c) {
    const int64_t end = std::min(N, (c + 1) * kChunk);
    for (int64_t n = c * kChunk; n < end; ++n)
      for (int64_t l = 0; l < L; ++l)
        for (int64_t f = 0; f < F; ++f) dst[(l * N + n) * F + f] = src[(n * L + l) * F + f];
  }
}

// tables: G (P, E, F) tables of one layout (G = 1 or 2); returns G outputs (N, L * F).
std::vector<torch::Tensor> forward(std::vector<torch::Tensor> tables, torch::Tensor coords, torch::Tensor resolution,
                                   torch::Tensor offset, torch::Tensor size) {
  TORCH_CHECK(tables.size() == 1 || tables.size() == 2, "hash_grid_cpu: one or two tables");
  coords = coords.contiguous();
  std::vector<const float*> table_ptrs;
  std::vector<float*> out_ptrs;
  std::vector<torch::Tensor> outs;
  for (auto& table : tables) {
    check_inputs(table, coords);
    TORCH_CHECK(table.sizes() == tables[0].sizes(), "hash_grid_cpu: tables of one layout");
    table = table.contiguous();
    table_ptrs.push_back(table.data_ptr<float>());
  }
  const int64_t N = coords.size(0), P = coords.size(1), D = coords.size(2);
  const int64_t E = tables[0].size(1), F = tables[0].size(2);
  const auto levels = make_levels(resolution, offset, size, D);
  for (size_t g = 0; g < tables.size(); ++g) {
    outs.push_back(torch::empty({N, static_cast<int64_t>(levels.size()) * F}, tables[0].options()));
    out_ptrs.push_back(outs.back().data_ptr<float>());
  }
  {
    pybind11::gil_scoped_release release;  // lets another Python thread run while the kernel does
    dispatch(D, F, [&](auto d, auto f) {
      forward_impl<decltype(d)::value, decltype(f)::value>(table_ptrs, coords.data_ptr<float>(), out_ptrs, N, P, E,
                                                           levels);
    });
  }
  return outs;
}

// Returns the G table gradients (undefined where not needed), the coordinate gradient (or undefined), and, given
// scratch gradients (all zero, one per table, see RowSparse), the indices (2, nnz) of the touched (sub-grid, row)
// pairs: each table gradient is then its (nnz, F) values there.
std::vector<torch::Tensor> backward(std::vector<torch::Tensor> grad_outs, std::vector<torch::Tensor> tables,
                                    torch::Tensor coords, torch::Tensor resolution, torch::Tensor offset,
                                    torch::Tensor size, std::vector<bool> need_tables, bool need_coords,
                                    std::vector<torch::Tensor> scratch) {
  TORCH_CHECK(grad_outs.size() == tables.size() && need_tables.size() == tables.size(),
              "hash_grid_cpu: one gradient and one flag per table");
  coords = coords.contiguous();
  const int64_t N = coords.size(0), P = coords.size(1), D = coords.size(2);
  const int64_t E = tables[0].size(1), F = tables[0].size(2), G = tables.size();
  const auto levels = make_levels(resolution, offset, size, D);
  const int64_t L = levels.size();
  std::vector<const float*> grad_ptrs, table_ptrs, level_ptrs;
  std::vector<float*> grad_table_ptrs;
  std::vector<torch::Tensor> dense, grad_levels;
  const std::vector<char> need(need_tables.begin(), need_tables.end());
  const bool any_table = std::find(need.begin(), need.end(), 1) != need.end();
  const bool fused = any_table && need_coords;  // both gradients in one pass (fused_backward_impl)
  const bool sparse = any_table && !scratch.empty();
  TORCH_CHECK(scratch.empty() || static_cast<int64_t>(scratch.size()) == G, "hash_grid_cpu: one scratch per table");
  std::vector<float*> scratch_ptrs(G, nullptr);
  for (int64_t g = 0; g < G; ++g) {
    check_inputs(tables[g], coords);
    tables[g] = tables[g].contiguous();
    grad_outs[g] = grad_outs[g].contiguous();
    table_ptrs.push_back(tables[g].data_ptr<float>());
    grad_ptrs.push_back(grad_outs[g].data_ptr<float>());
    dense.push_back(need[g] && !sparse ? torch::zeros_like(tables[g]) : torch::Tensor());
    if (sparse && need[g]) {
      TORCH_CHECK(scratch[g].is_contiguous() && scratch[g].sizes() == tables[g].sizes() &&
                  scratch[g].scalar_type() == torch::kFloat32, "hash_grid_cpu: scratch shaped as its table");
      scratch_ptrs[g] = scratch[g].data_ptr<float>();
    }
    grad_table_ptrs.push_back(dense.back().defined() ? dense.back().data_ptr<float>() : nullptr);
    // Level-major copy of the output gradient for the table pass (one transpose instead of L * P strided reads).
    const bool level_copy = need[g] || fused;
    grad_levels.push_back(level_copy ? torch::empty({L, N, F}, grad_outs[g].options()) : torch::Tensor());
    level_ptrs.push_back(level_copy ? grad_levels.back().data_ptr<float>() : nullptr);
  }
  torch::Tensor grad_coords = need_coords ? torch::empty_like(coords) : torch::Tensor();
  torch::Tensor partial = fused ? torch::zeros({kBlocks, P, N, D}, coords.options()) : torch::Tensor();
  torch::Tensor indices;
  std::vector<torch::Tensor> results;
  {
    pybind11::gil_scoped_release release;
    for (int64_t g = 0; g < G; ++g)
      if (level_ptrs[g]) level_major(grad_ptrs[g], grad_levels[g].data_ptr<float>(), N, L, F);
    // The table pass (fused with the point gradient where that is needed too) into sink.
    auto table_pass = [&](auto d, auto f, auto& sink) {
      constexpr int kD = decltype(d)::value, kF = decltype(f)::value;
      if (fused)
        fused_backward_impl<kD, kF>(level_ptrs, table_ptrs, coords.data_ptr<float>(), sink, need,
                                    partial.data_ptr<float>(), grad_coords.data_ptr<float>(), N, P, E, levels);
      else
        table_backward_impl<kD, kF>(level_ptrs, coords.data_ptr<float>(), sink, need, N, P, E, levels);
    };
    dispatch(D, F, [&](auto d, auto f) {
      constexpr int kD = decltype(d)::value, kF = decltype(f)::value;
      if (sparse) {
        RowSparse sink{scratch_ptrs, F, std::vector<char>(P * E, 0)};
        table_pass(d, f, sink);
        std::vector<std::array<int64_t, 2>> ranges;
        for (int64_t p = 0; p < P; ++p)
          for (int64_t l = 0; l < L; ++l) ranges.push_back({p * E + levels[l].offset, levels[l].size});
        sink.gather(ranges, E, indices, results);
      } else if (any_table) {
        DenseRows sink{grad_table_ptrs, F};
        table_pass(d, f, sink);
        results = dense;
      }
      if (need_coords && !fused)
        coords_backward_impl<kD, kF>(grad_ptrs, table_ptrs, coords.data_ptr<float>(),
                                     grad_coords.data_ptr<float>(), N, P, E, levels);
    });
  }
  results.resize(G);
  results.push_back(grad_coords);
  results.push_back(indices);
  return results;
}

}  // namespace

PYBIND11_MODULE(TORCH_EXTENSION_NAME, m) {
  m.def("forward", &forward, "hash grid forward of one or two tables (CPU)");
  m.def("backward", &backward, "hash grid backward of one or two tables (CPU)");
}
