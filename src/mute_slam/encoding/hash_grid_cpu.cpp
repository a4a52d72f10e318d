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
// weights are the same, so each corner is computed once and read from every table. Several sub-maps can share
// one call too (Grids): each point is read with its owner's levels and tables (owner (N,) int64; -1, no sub-map:
// zeros). The passes visit the points sub-map by sub-map (a stable counting sort, so every table's rows stay in
// cache as in one call per sub-map, and every sum keeps that order): the call gathers its inputs into that order
// and scatters its results back once, so a batch spread over sub-maps needs no sort, slices or scatter around it.
//
// Forward and the table gradient run level-major (one level's rows stay in cache); each (level, sub-grid)
// job of the table gradient owns a disjoint slice of the gradient, so no atomics are needed. The point
// gradient runs level-major inside chunks of points that each thread owns, so its sums do not depend on the
// thread count. Where both gradients are needed (mapping with poses) one pass serves both (fused_backward_impl).
// Every pass tests each point's coordinates once (inside_mask), not once per level. On a dense plane (every level
// at the paper's sizing) a point's corners are two pairs of adjacent rows, which the table gradient updates a pair
// at a time (add_dense_plane), and the point gradient comes from the four corners' dot products (bilinear_grad).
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

// Written as the fused multiply-add that the per-corner `+=` contracts to where the CPU has one.
inline float multiply_add(float a, float b, float c) {
#ifdef __FMA__
  return std::fma(a, b, c);
#else
  return c + a * b;
#endif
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

// A dense plane's corners 00, 10, 01, 11 (corners() order) are the rows at `low` and after it, and the same two
// R rows on. dots[j] += the output gradient's dot product with corner j's row (summed over the tables by repeated
// calls).
template <int F>
inline void add_corner_dots(const float* low, int64_t resolution, const float* go, float* dots) {
  const float* high = low + resolution * F;
  for (int f = 0; f < F; ++f) {
    dots[0] += go[f] * low[f];
    dots[1] += go[f] * low[F + f];
    dots[2] += go[f] * high[f];
    dots[3] += go[f] * high[F + f];
  }
}

// The derivative of a bilinear interpolation by its fractions, from the corner dots: with weights (1 - x)(1 - y),
// x (1 - y), (1 - x) y, x y, d/dx = (1 - y)(c10 - c00) + y (c11 - c01) and d/dy = (1 - x)(c01 - c00) + x (c11 - c10).
// It is add_weight_grad's sum over the corners and tables in a third of the operations, rounded differently (about
// 1e-7 relative).
inline void bilinear_grad(const float* dots, const float* frac, float* grad) {
  const float x = frac[0], y = frac[1];
  grad[0] = (1.f - y) * (dots[1] - dots[0]) + y * (dots[3] - dots[2]);
  grad[1] = (1.f - x) * (dots[2] - dots[0]) + x * (dots[3] - dots[1]);
}

// Whether all P * D coordinates of a point are in [0, 1] (NaN is outside).
inline bool inside(const float* u, int64_t PD) {
  for (int64_t i = 0; i < PD; ++i)
    if (!(u[i] >= 0.f && u[i] <= 1.f)) return false;
  return true;
}
// The sub-maps of one call: per sub-map its levels, its G tables and its rows per sub-grid (E), and the points
// in the order the passes visit them. All sub-maps have the same P, D, F and level count.
struct Grids {
  std::vector<std::vector<Level>> levels;        // [K][L]
  std::vector<std::vector<const float*>> tables;  // [K][G]
  std::vector<int64_t> E;                         // [K]
  int64_t L, G;
  // Pass point i is input point row[i]; with owners (owned) the M owned points sorted by owner (stably), else the
  // input as it is (row empty, M = N). Sub-map k's points are the run [run[k], run[k + 1]).
  bool owned;
  std::vector<int64_t> row, run;
  int64_t N, M;
  torch::Tensor coords;  // (M, P, D) in pass order

  // The part of sub-map k's run inside [begin, end).
  std::array<int64_t, 2> part(int64_t k, int64_t begin, int64_t end) const {
    return {std::max(begin, run[k]), std::min(end, run[k + 1])};
  }
};

// Rows (M, W) in pass order from an (N, W) tensor, and back into (N, W) rows of dst: the passes read and write
// in pass order only, so an input with owners is gathered once and its results scattered once.
torch::Tensor gather_rows(const Grids& grids, const torch::Tensor& src) {
  const int64_t W = src.numel() / grids.N;
  torch::Tensor dst = torch::empty({grids.M, W}, src.options());
  const float* from = src.data_ptr<float>();
  float* to = dst.data_ptr<float>();
#pragma omp parallel for schedule(static)
  for (int64_t i = 0; i < grids.M; ++i) std::copy_n(from + grids.row[i] * W, W, to + i * W);
  return dst;
}

void scatter_rows(const Grids& grids, const torch::Tensor& src, torch::Tensor& dst) {
  const int64_t W = src.numel() / std::max<int64_t>(grids.M, 1);
  const float* from = src.data_ptr<float>();
  float* to = dst.data_ptr<float>();
#pragma omp parallel for schedule(static)
  for (int64_t i = 0; i < grids.M; ++i) std::copy_n(from + i * W, W, to + grids.row[i] * W);
}

// Sub-map k's level l as the passes read it: its Level, the first row of the level (sub-grid 0) in each of its
// tables and in the gradient (rows counted over (P, E)), and the rows between sub-grids. Built once per job; a
// pass copies a run's view to locals, so its loop over the run's points reads nothing per point but the point.
struct LevelView {
  Level lv;
  const float* table[2];
  int64_t first_row, grid_rows;
};

std::vector<LevelView> level_views(const Grids& grids, int64_t l, int64_t F) {
  std::vector<LevelView> views(grids.E.size());
  for (size_t k = 0; k < views.size(); ++k) {
    const Level& lv = grids.levels[k][l];
    views[k] = {lv, {nullptr, nullptr}, lv.offset, grids.E[k]};
    for (int64_t g = 0; g < grids.G; ++g) views[k].table[g] = grids.tables[k][g] + lv.offset * F;
  }
  return views;
}

// inside() of every pass point, once: the passes below visit each point once per level (and sub-grid), and the
// NaN-safe comparisons cost about as much as a corner lookup there.
std::vector<char> inside_mask(const float* coords, int64_t M, int64_t PD) {
  std::vector<char> in(M);
#pragma omp parallel for schedule(static)
  for (int64_t i = 0; i < M; ++i) in[i] = inside(coords + i * PD, PD);
  return in;
}

std::vector<Level> make_levels(const int64_t* r, const int64_t* o, const int64_t* s, int64_t L, int D) {
  std::vector<Level> levels(L);
  for (int64_t l = 0; l < L; ++l) {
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

// The Grids of a call: tables holds K * G tables (sub-map by sub-map, each with its G tables of one layout);
// resolution, offset and size are (K, L) (or (L,) for K = 1); owner is (N,) int64 in [-1, K) or empty (K = 1).
Grids make_grids(std::vector<torch::Tensor>& tables, const torch::Tensor& coords, torch::Tensor owner,
                 torch::Tensor resolution, torch::Tensor offset, torch::Tensor size) {
  resolution = resolution.reshape({-1, resolution.size(-1)}).contiguous();
  offset = offset.reshape({-1, offset.size(-1)}).contiguous();
  size = size.reshape({-1, size.size(-1)}).contiguous();
  const int64_t K = resolution.size(0), L = resolution.size(1), N = coords.size(0), D = coords.size(2);
  TORCH_CHECK(K >= 1 && !tables.empty() && static_cast<int64_t>(tables.size()) % K == 0,
              "hash_grid_cpu: the same number of tables for every sub-map");
  const int64_t G = tables.size() / K;
  TORCH_CHECK(G == 1 || G == 2, "hash_grid_cpu: one or two tables per sub-map");
  Grids grids{{}, {}, {}, L, G, owner.numel() > 0, {}, {0, N}, N, N, coords.contiguous()};
  for (int64_t k = 0; k < K; ++k) {
    grids.levels.push_back(make_levels(resolution.data_ptr<int64_t>() + k * L, offset.data_ptr<int64_t>() + k * L,
                                       size.data_ptr<int64_t>() + k * L, L, D));
    grids.tables.emplace_back();
    for (int64_t g = 0; g < G; ++g) {
      auto& table = tables[k * G + g];
      check_inputs(table, coords);
      TORCH_CHECK(table.sizes() == tables[k * G].sizes() && table.size(2) == tables[0].size(2),
                  "hash_grid_cpu: a sub-map's tables of one layout, every sub-map's of one feature count");
      table = table.contiguous();
      grids.tables[k].push_back(table.data_ptr<float>());
    }
    grids.E.push_back(tables[k * G].size(1));
  }
  if (!grids.owned) {
    TORCH_CHECK(K == 1, "hash_grid_cpu: an owner per point for several sub-maps");
    return grids;
  }
  TORCH_CHECK(owner.scalar_type() == torch::kInt64 && owner.dim() == 1 && owner.size(0) == N,
              "hash_grid_cpu: owner (N,) int64");
  owner = owner.contiguous();
  const int64_t* o = owner.data_ptr<int64_t>();
  std::vector<int64_t> start(K + 1, 0);
  for (int64_t n = 0; n < N; ++n) {
    TORCH_CHECK(o[n] >= -1 && o[n] < K, "hash_grid_cpu: owner out of range");
    if (o[n] >= 0) ++start[o[n] + 1];
  }
  for (int64_t k = 0; k < K; ++k) start[k + 1] += start[k];
  grids.run = start;
  grids.M = start[K];
  grids.row.resize(grids.M);
  for (int64_t n = 0; n < N; ++n)
    if (o[n] >= 0) grids.row[start[o[n]]++] = n;
  grids.coords = gather_rows(grids, grids.coords).view({grids.M, coords.size(1), D});
  return grids;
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

// outs: G (N, L * F) outputs, zero in the rows of unowned points (the caller's).
template <int D, int F>
void forward_impl(const Grids& grids, const std::vector<float*>& outs, int64_t P) {
  const int64_t L = grids.L, G = grids.G, M = grids.M, K = grids.E.size();
  const float* coords = grids.coords.data_ptr<float>();
  const int64_t chunks = (M + kChunk - 1) / kChunk;
  const std::vector<char> in = inside_mask(coords, M, P * D);
#pragma omp parallel
  {
    flush_denormals();
#pragma omp for collapse(2) schedule(dynamic)
    for (int64_t l = 0; l < L; ++l) {
      for (int64_t c = 0; c < chunks; ++c) {
        const std::vector<LevelView> views = level_views(grids, l, F);
        int64_t index[1 << D];
        float weight[1 << D], frac[D];
        for (int64_t k = 0; k < K; ++k) {
          const auto [begin, end] = grids.part(k, c * kChunk, (c + 1) * kChunk);
          const LevelView view = views[k];
          for (int64_t i = begin; i < end; ++i) {
            float acc[2][F] = {{0.f}};
            for (int64_t p = 0; in[i] && p < P; ++p) {
              corners<D>(coords + (i * P + p) * D, view.lv, index, weight, frac);
              for (int64_t g = 0; g < G; ++g) {
                const float* base = view.table[g] + p * view.grid_rows * F;
                for (int j = 0; j < (1 << D); ++j) {
                  const float* row = base + index[j] * F;
                  for (int f = 0; f < F; ++f) acc[g][f] += weight[j] * row[f];
                }
              }
            }
            for (int64_t g = 0; g < G; ++g) {
              float* o = outs[g] + i * L * F + l * F;
              for (int f = 0; f < F; ++f) o[f] = acc[g][f];
            }
          }
        }
      }
    }
  }
}

// The point gradient: chunks of points in parallel, and inside a chunk level by level (one level's rows stay in
// cache, as in the forward pass) into the chunk's own sums. Each thread writes only its own points and every
// point sums its levels in order, so the result does not depend on the thread count. grad_coords (N, P, D) is
// zero in the rows of unowned points (the caller's).
template <int D, int F>
void coords_backward_impl(const Grids& grids, const std::vector<const float*>& grad_outs, float* grad_coords,
                          int64_t P) {
  const int64_t L = grids.L, G = grids.G, M = grids.M, PD = P * D, K = grids.E.size();
  const float* coords = grids.coords.data_ptr<float>();
  const int64_t chunks = (M + kChunk - 1) / kChunk;
#pragma omp parallel
  {
    flush_denormals();
    std::vector<float> sums(kChunk * PD);
    std::vector<char> in(kChunk);
#pragma omp for schedule(dynamic)
    for (int64_t c = 0; c < chunks; ++c) {
      const int64_t start = c * kChunk, end = std::min(M, start + kChunk);
      std::fill(sums.begin(), sums.end(), 0.f);
      for (int64_t i = start; i < end; ++i) in[i - start] = inside(coords + i * PD, PD);
      int64_t index[1 << D];
      float weight[1 << D], frac[D];
      for (int64_t l = 0; l < L; ++l) {
        const std::vector<LevelView> views = level_views(grids, l, F);
        for (int64_t k = 0; k < K; ++k) {
          const auto [begin, finish] = grids.part(k, start, end);
          const LevelView view = views[k];
          const float scale = static_cast<float>(view.lv.resolution - 1);
          for (int64_t i = begin; i < finish; ++i) {
            for (int64_t p = 0; in[i - start] && p < P; ++p) {
              corners<D>(coords + (i * P + p) * D, view.lv, index, weight, frac);
              float level_grad[D] = {0.f};
              if (D == 2 && !view.lv.hashed) {
                float dots[4] = {0.f, 0.f, 0.f, 0.f};
                for (int64_t g = 0; g < G; ++g)
                  add_corner_dots<F>(view.table[g] + (p * view.grid_rows + index[0]) * F, view.lv.resolution,
                                     grad_outs[g] + i * L * F + l * F, dots);
                bilinear_grad(dots, frac, level_grad);
              } else {
                for (int64_t g = 0; g < G; ++g) {
                  const float* go = grad_outs[g] + i * L * F + l * F;
                  const float* rows = view.table[g] + p * view.grid_rows * F;
                  for (int j = 0; j < (1 << D); ++j) {
                    const float* row = rows + index[j] * F;
                    float dot = 0.f;
                    for (int f = 0; f < F; ++f) dot += go[f] * row[f];
                    add_weight_grad<D>(j, dot, frac, level_grad);
                  }
                }
              }
              float* sum = sums.data() + ((i - start) * P + p) * D;
              for (int d = 0; d < D; ++d) sum[d] += scale * level_grad[d];
            }
          }
        }
      }
      for (int64_t i = start; i < end; ++i)
        std::copy_n(sums.data() + (i - start) * PD, PD, grad_coords + i * PD);
    }
  }
}

// Where the table passes add a weighted output gradient: base(k, g) is sub-map k's table g's gradient, whose row r
// (rows counted over (P, E)) the passes add to after mark(r). A job owns its rows, so neither sink needs atomics.
struct DenseRows {  // the whole (P, E, F) gradient of every table, zero-filled; [K][G]
  const std::vector<std::vector<float*>>& grads;
  float* base(int64_t k, int64_t g) const { return grads[k][g]; }
  void mark(int64_t) {}
};

// The row-sparse gradient of one sub-map's tables: sums go to a persistent all-zero scratch gradient per table (the
// caller's, so no zero fill of a whole table per call) and mark the rows they touch; gather() lists the touched
// rows in row order with their sums and zeros them in the scratch again.
struct RowSparse {
  const std::vector<float*>& scratch;  // (P, E, F) per table, null where no gradient is needed
  int64_t F;
  std::vector<char> touched;  // (P * E)

  float* base(int64_t /*k: always 0*/, int64_t g) const { return scratch[g]; }
  void mark(int64_t r) { touched[r] = 1; }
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

// A dense plane's four corners are two pairs of adjacent rows, index and index + 1, then the same R rows on
// (corners 00 and 10, then 01 and 11, as corners() orders them). Adding the weighted output gradient a pair at a
// time, through pointers that cannot alias, lets the compiler move each pair's 2F floats in one vector load and
// store; every row gets the same sums in the same order as corner by corner (the four rows are distinct), to
// the bit.
template <int F>
inline void add_pair(float* __restrict rows, float w0, float w1, const float* __restrict go) {
  for (int f = 0; f < F; ++f) rows[f] = multiply_add(w0, go[f], rows[f]);
  for (int f = 0; f < F; ++f) rows[F + f] = multiply_add(w1, go[f], rows[F + f]);
}

template <int F, typename Sink>
inline void add_dense_plane(float* grad, int64_t first, int64_t index, int64_t resolution, const float* weight,
                            const float* go, Sink& sink) {
  const int64_t low = first + index, high = low + resolution;
  sink.mark(low), sink.mark(low + 1), sink.mark(high), sink.mark(high + 1);
  add_pair<F>(grad + low * F, weight[0], weight[1], go);
  add_pair<F>(grad + high * F, weight[2], weight[3], go);
}

// Where a (level, sub-grid p) job adds sub-map k's table gradients: each table's gradient in grad (null where that
// table needs none), and the returned first row of the level in sub-grid p (rows counted over (P, E)).
template <typename Sink>
inline int64_t gradient_rows(const LevelView& view, int64_t k, int64_t p, int64_t G, const std::vector<char>& need,
                             Sink& sink, float* (&grad)[2]) {
  for (int64_t g = 0; g < 2; ++g) grad[g] = g < G && need[k * G + g] ? sink.base(k, g) : nullptr;
  return p * view.grid_rows + view.first_row;
}

// The table gradient: one (level, sub-grid) job per task, finest levels first (they miss the cache most). A
// job owns a disjoint slice of every table gradient (its level and sub-grid in every sub-map), so the scatter
// needs no atomics. grad_levels holds each table's output gradient level-major in pass order, (L, M, F), so a
// job reads it contiguously. need[k * G + g]: whether sub-map k's table g needs its gradient.
template <int D, int F, typename Sink>
void table_backward_impl(const Grids& grids, const std::vector<const float*>& grad_levels, Sink& sink,
                         const std::vector<char>& need, int64_t P) {
  const int64_t L = grids.L, G = grids.G, M = grids.M, K = grids.E.size();
  const float* coords = grids.coords.data_ptr<float>();
  const std::vector<char> in = inside_mask(coords, M, P * D);
#pragma omp parallel
  {
    flush_denormals();
#pragma omp for schedule(dynamic)
    for (int64_t job = 0; job < L * P; ++job) {
      const int64_t l = L - 1 - job / P, p = job % P;
      const std::vector<LevelView> views = level_views(grids, l, F);
      int64_t index[1 << D];
      float weight[1 << D], frac[D];
      for (int64_t k = 0; k < K; ++k) {
        const LevelView view = views[k];
        float* grad[2];
        const int64_t first = gradient_rows(view, k, p, G, need, sink, grad);
        for (int64_t i = grids.run[k]; i < grids.run[k + 1]; ++i) {
          if (!in[i]) continue;
          corners<D>(coords + (i * P + p) * D, view.lv, index, weight, frac);
          for (int64_t g = 0; g < G; ++g) {
            if (!grad[g]) continue;
            const float* go = grad_levels[g] + (l * M + i) * F;
            if (D == 2 && !view.lv.hashed) {
              add_dense_plane<F>(grad[g], first, index[0], view.lv.resolution, weight, go, sink);
              continue;
            }
            for (int j = 0; j < (1 << D); ++j) {
              sink.mark(first + index[j]);
              float* row = grad[g] + (first + index[j]) * F;
              for (int f = 0; f < F; ++f) row[f] += weight[j] * go[f];
            }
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
// into its own plane of `partial` (kBlocks, P, M, D); the blocks are summed in order afterwards, so the result
// does not depend on the thread count.
constexpr int64_t kBlocks = 4;

template <int D, int F, typename Sink>
void fused_backward_impl(const Grids& grids, const std::vector<const float*>& grad_levels, Sink& sink,
                         const std::vector<char>& need, float* partial, float* grad_coords, int64_t P) {
  const int64_t L = grids.L, G = grids.G, M = grids.M, K = grids.E.size();
  const float* coords = grids.coords.data_ptr<float>();
  const std::vector<char> in = inside_mask(coords, M, P * D);
#pragma omp parallel
  {
    flush_denormals();
#pragma omp for schedule(dynamic)
    for (int64_t job = 0; job < kBlocks * P; ++job) {
      const int64_t b = job / P, p = job % P;
      float* sums = partial + (b * P + p) * M * D;
      int64_t index[1 << D];
      float weight[1 << D], frac[D];
      for (int64_t l = L - 1 - b; l >= 0; l -= kBlocks) {
        const std::vector<LevelView> views = level_views(grids, l, F);
        for (int64_t k = 0; k < K; ++k) {
          const LevelView view = views[k];
          const float scale = static_cast<float>(view.lv.resolution - 1);
          float* grad[2];
          const int64_t first = gradient_rows(view, k, p, G, need, sink, grad);
          for (int64_t i = grids.run[k]; i < grids.run[k + 1]; ++i) {
            if (!in[i]) continue;
            corners<D>(coords + (i * P + p) * D, view.lv, index, weight, frac);
            float level_grad[D] = {0.f};
            if (D == 2 && !view.lv.hashed) {
              float dots[4] = {0.f, 0.f, 0.f, 0.f};
              for (int64_t g = 0; g < G; ++g) {
                const float* go = grad_levels[g] + (l * M + i) * F;
                add_corner_dots<F>(view.table[g] + (p * view.grid_rows + index[0]) * F, view.lv.resolution, go,
                                   dots);
                if (grad[g]) add_dense_plane<F>(grad[g], first, index[0], view.lv.resolution, weight, go, sink);
              }
              bilinear_grad(dots, frac, level_grad);
            } else {
              for (int64_t g = 0; g < G; ++g) {
                const float* go = grad_levels[g] + (l * M + i) * F;
                const float* rows = view.table[g] + p * view.grid_rows * F;
                for (int j = 0; j < (1 << D); ++j) {
                  const float* row = rows + index[j] * F;
                  float dot = 0.f;
                  for (int f = 0; f < F; ++f) dot += go[f] * row[f];
                  if (grad[g]) {
                    sink.mark(first + index[j]);
                    float* grad_row = grad[g] + (first + index[j]) * F;
                    for (int f = 0; f < F; ++f) grad_row[f] += weight[j] * go[f];
                  }
                  add_weight_grad<D>(j, dot, frac, level_grad);
                }
              }
            }
            float* sum = sums + i * D;
            for (int d = 0; d < D; ++d) sum[d] += scale * level_grad[d];
          }
        }
      }
    }
    // grad_coords (N, P, D): the blocks' sums, added in block order, in the input rows.
#pragma omp for schedule(static)
    for (int64_t i = 0; i < M; ++i)
      for (int64_t p = 0; p < P; ++p)
        for (int d = 0; d < D; ++d) {
          float total = 0.f;
          for (int64_t b = 0; b < kBlocks; ++b) total += partial[((b * P + p) * M + i) * D + d];
          grad_coords[(i * P + p) * D + d] = total;
        }
  }
}

// The output gradient (M, L, F) copied level-major, (L, M, F), for the table pass: chunks of points in parallel,
// each read once in order (torch's strided copy of the transpose runs on one thread).
void level_major(const float* src, float* dst, int64_t M, int64_t L, int64_t F) {
  const int64_t chunks = (M + kChunk - 1) / kChunk;
#pragma omp parallel for schedule(static)
  for (int64_t c = 0; c < chunks; ++c) {
    const int64_t end = std::min(M, (c + 1) * kChunk);
    for (int64_t i = c * kChunk; i < end; ++i)
      for (int64_t l = 0; l < L; ++l)
        for (int64_t f = 0; f < F; ++f) dst[(l * M + i) * F + f] = src[(i * L + l) * F + f];
  }
}

// tables: K sub-maps' G tables each (see make_grids); returns G outputs (N, L * F), zeros where owner is -1.
std::vector<torch::Tensor> forward(std::vector<torch::Tensor> tables, torch::Tensor coords, torch::Tensor owner,
                                   torch::Tensor resolution, torch::Tensor offset, torch::Tensor size) {
  coords = coords.contiguous();
  const Grids grids = make_grids(tables, coords, owner, resolution, offset, size);
  const int64_t N = grids.N, P = coords.size(1), D = coords.size(2), F = tables[0].size(2);
  const bool owned = grids.owned;
  std::vector<float*> out_ptrs;
  std::vector<torch::Tensor> outs, staged;  // staged: the outputs in pass order, where that is not the input's
  for (int64_t g = 0; g < grids.G; ++g) {
    outs.push_back(grids.M < N ? torch::zeros({N, grids.L * F}, tables[0].options())
                               : torch::empty({N, grids.L * F}, tables[0].options()));
    staged.push_back(owned ? torch::empty({grids.M, grids.L * F}, tables[0].options()) : outs.back());
    out_ptrs.push_back(staged.back().data_ptr<float>());
  }
  {
    pybind11::gil_scoped_release release;  // lets another Python thread run while the kernel does
    dispatch(D, F, [&](auto d, auto f) {
      forward_impl<decltype(d)::value, decltype(f)::value>(grids, out_ptrs, P);
    });
    for (int64_t g = 0; owned && g < grids.G; ++g) scatter_rows(grids, staged[g], outs[g]);
  }
  return outs;
}

// Returns the K * G table gradients (undefined where not needed), the coordinate gradient (or undefined), and,
// given scratch gradients (one sub-map only; all zero, one per table, see RowSparse), the indices (2, nnz) of the
// touched (sub-grid, row) pairs: each table gradient is then its (nnz, F) values there.
std::vector<torch::Tensor> backward(std::vector<torch::Tensor> grad_outs, std::vector<torch::Tensor> tables,
                                    torch::Tensor coords, torch::Tensor owner, torch::Tensor resolution,
                                    torch::Tensor offset, torch::Tensor size, std::vector<bool> need_tables,
                                    bool need_coords, std::vector<torch::Tensor> scratch) {
  coords = coords.contiguous();
  const Grids grids = make_grids(tables, coords, owner, resolution, offset, size);
  const int64_t K = grids.E.size(), G = grids.G, L = grids.L, N = grids.N, M = grids.M;
  TORCH_CHECK(static_cast<int64_t>(grad_outs.size()) == G && static_cast<int64_t>(need_tables.size()) == K * G,
              "hash_grid_cpu: one gradient per output and one flag per table");
  const int64_t P = coords.size(1), D = coords.size(2), F = tables[0].size(2);
  const std::vector<char> need(need_tables.begin(), need_tables.end());
  const bool any_table = std::find(need.begin(), need.end(), 1) != need.end();
  const bool fused = any_table && need_coords;  // both gradients in one pass (fused_backward_impl)
  const bool sparse = any_table && !scratch.empty();
  TORCH_CHECK(scratch.empty() || (K == 1 && static_cast<int64_t>(scratch.size()) == G),
              "hash_grid_cpu: one scratch per table, one sub-map");
  std::vector<float*> scratch_ptrs(G, nullptr);
  std::vector<std::vector<float*>> grad_table_ptrs(K, std::vector<float*>(G, nullptr));
  std::vector<torch::Tensor> dense(K * G);
  for (int64_t k = 0; k < K; ++k)
    for (int64_t g = 0; g < G; ++g) {
      if (!need[k * G + g]) continue;
      if (sparse) {
        TORCH_CHECK(scratch[g].is_contiguous() && scratch[g].sizes() == tables[g].sizes() &&
                    scratch[g].scalar_type() == torch::kFloat32, "hash_grid_cpu: scratch shaped as its table");
        scratch_ptrs[g] = scratch[g].data_ptr<float>();
      } else {
        dense[k * G + g] = torch::zeros_like(tables[k * G + g]);
        grad_table_ptrs[k][g] = dense[k * G + g].data_ptr<float>();
      }
    }
  const bool owned = grids.owned;
  std::vector<const float*> grad_ptrs, level_ptrs;
  std::vector<torch::Tensor> grad_levels;
  for (int64_t g = 0; g < G; ++g) {
    grad_outs[g] = grad_outs[g].contiguous();
    if (owned) grad_outs[g] = gather_rows(grids, grad_outs[g]);  // in pass order
    grad_ptrs.push_back(grad_outs[g].data_ptr<float>());
    // Level-major copy of the output gradient for the table pass (one transpose instead of L * P strided reads).
    bool level_copy = fused;
    for (int64_t k = 0; k < K; ++k) level_copy = level_copy || need[k * G + g];
    grad_levels.push_back(level_copy ? torch::empty({L, M, F}, grad_outs[g].options()) : torch::Tensor());
    level_ptrs.push_back(level_copy ? grad_levels.back().data_ptr<float>() : nullptr);
  }
  // The point gradient in pass order (grids.coords' shape), then in the input's rows.
  torch::Tensor grad_pass = need_coords ? torch::empty_like(grids.coords) : torch::Tensor();
  torch::Tensor partial = fused ? torch::zeros({kBlocks, P, M, D}, coords.options()) : torch::Tensor();
  torch::Tensor indices;
  std::vector<torch::Tensor> results;
  {
    pybind11::gil_scoped_release release;
    for (int64_t g = 0; g < G; ++g)
      if (level_ptrs[g]) level_major(grad_ptrs[g], grad_levels[g].data_ptr<float>(), M, L, F);
    // The table pass (fused with the point gradient where that is needed too) into sink.
    auto table_pass = [&](auto d, auto f, auto& sink) {
      constexpr int kD = decltype(d)::value, kF = decltype(f)::value;
      if (fused)
        fused_backward_impl<kD, kF>(grids, level_ptrs, sink, need, partial.data_ptr<float>(),
                                    grad_pass.data_ptr<float>(), P);
      else
        table_backward_impl<kD, kF>(grids, level_ptrs, sink, need, P);
    };
    dispatch(D, F, [&](auto d, auto f) {
      constexpr int kD = decltype(d)::value, kF = decltype(f)::value;
      if (sparse) {
        RowSparse sink{scratch_ptrs, F, std::vector<char>(P * grids.E[0], 0)};
        table_pass(d, f, sink);
        std::vector<std::array<int64_t, 2>> ranges;
        for (int64_t p = 0; p < P; ++p)
          for (const Level& lv : grids.levels[0]) ranges.push_back({p * grids.E[0] + lv.offset, lv.size});
        sink.gather(ranges, grids.E[0], indices, results);
      } else if (any_table) {
        DenseRows sink{grad_table_ptrs};
        table_pass(d, f, sink);
        results = dense;
      }
      if (need_coords && !fused)
        coords_backward_impl<kD, kF>(grids, grad_ptrs, grad_pass.data_ptr<float>(), P);
    });
  }
  torch::Tensor grad_coords = grad_pass;
  if (need_coords && owned) {
    grad_coords = M < N ? torch::zeros_like(coords) : torch::empty_like(coords);
    scatter_rows(grids, grad_pass, grad_coords);
  }
  results.resize(K * G);
  results.push_back(grad_coords);
  results.push_back(indices);
  return results;
}

// The owner of each point: the first of K boxes (bounds (K, 2, 3): min, max) that contains it, -1 for none; box k
// tests points[k] (N, 3), the points in its sub-map's frame (the same tensor for every sub-map that never moved).
// The boxes are closed and a NaN coordinate is outside, as MultiMap's comparisons in PyTorch, which take a few
// passes over the points per sub-map where this takes one over all of them.
torch::Tensor route(const std::vector<torch::Tensor>& points, const torch::Tensor& bounds) {
  const int64_t K = static_cast<int64_t>(points.size());
  TORCH_CHECK(K >= 1 && bounds.dim() == 3 && bounds.size(0) == K && bounds.size(1) == 2 && bounds.size(2) == 3 &&
              bounds.scalar_type() == torch::kFloat32 && bounds.is_contiguous() && bounds.device().is_cpu(),
              "hash_grid_cpu.route: bounds (K, 2, 3) float32 on CPU, one box per point tensor");
  const int64_t N = points[0].size(0);
  std::vector<const float*> p(K);
  for (int64_t k = 0; k < K; ++k) {
    const auto& x = points[k];
    TORCH_CHECK(x.dim() == 2 && x.size(0) == N && x.size(1) == 3 && x.scalar_type() == torch::kFloat32 &&
                x.is_contiguous() && x.device().is_cpu(), "hash_grid_cpu.route: points (N, 3) float32 on CPU");
    p[k] = x.data_ptr<float>();
  }
  const float* b = bounds.data_ptr<float>();
  torch::Tensor owner = torch::empty({N}, torch::kInt64);
  int64_t* out = owner.data_ptr<int64_t>();
#pragma omp parallel for schedule(static) if (N > kChunk)
  for (int64_t n = 0; n < N; ++n) {
    int64_t found = -1;
    for (int64_t k = 0; k < K && found < 0; ++k) {
      const float* x = p[k] + 3 * n;
      const float* lo = b + 6 * k;
      if (x[0] >= lo[0] && x[0] <= lo[3] && x[1] >= lo[1] && x[1] <= lo[4] && x[2] >= lo[2] && x[2] <= lo[5])
        found = k;
    }
    out[n] = found;
  }
  return owner;
}

}  // namespace

PYBIND11_MODULE(TORCH_EXTENSION_NAME, m) {
  m.def("route", &route, "the first of K boxes containing each point, -1 for none (CPU)");
  m.def("forward", &forward, "hash grid forward of one or two tables per sub-map, one or more sub-maps (CPU)");
  m.def("backward", &backward, "hash grid backward of one or two tables per sub-map, one or more sub-maps (CPU)");
}
