// Multi-resolution hash grid (Instant-NGP) for P sub-grids of dimension D whose outputs are summed:
// the tri-plane encoder is P=3, D=2 and the 3-D grid ablation P=1, D=3.
//
// Layout (shared with mute_slam/encoding/layout.py, which is the specification):
//   table  (P, E, F) float32: level l occupies rows [offset[l], offset[l] + size[l]) of every sub-grid.
//   coords (N, P, D) float32: normalised coordinates in [0, 1]; a point outside gets zeros and no gradient.
//   level l has R = resolution[l] vertices per axis; x = u * (R - 1), cell = clamp(floor(x), 0, R - 2).
//   dense levels (R^D <= size) index i + R j + R^2 k; hashed ones (i ^ j*2654435761 ^ k*805459861) mod size
//   in uint32 arithmetic.
//   out    (N, L * F), level-major.
//
// Forward and the table gradient run level-major (one level's rows stay in cache); each (level, sub-grid)
// job of the table gradient owns a disjoint slice of the gradient, so no atomics are needed.
#include <torch/extension.h>
#include <omp.h>
#include <xmmintrin.h>
#include <pmmintrin.h>
#include <algorithm>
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

// Corner indices and weights of one point in one level. Returns false when the point is outside [0,1]^D.
template <int D>
inline bool corners(const float* u, const Level& lv, int64_t* index, float* weight, float* frac) {
  int64_t cell[D];
  for (int d = 0; d < D; ++d) {
    if (!(u[d] >= 0.f && u[d] <= 1.f)) return false;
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
  return true;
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
void forward_impl(const float* table, const float* coords, float* out, int64_t N, int64_t P, int64_t E,
                  const std::vector<Level>& levels) {
  const int64_t L = levels.size();
  const int64_t chunks = (N + kChunk - 1) / kChunk;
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
          float acc[F] = {0.f};
          for (int64_t p = 0; p < P; ++p) {
            if (!corners<D>(coords + (n * P + p) * D, lv, index, weight, frac)) continue;
            const float* base = table + (p * E + lv.offset) * F;
            for (int k = 0; k < (1 << D); ++k) {
              const float* row = base + index[k] * F;
              for (int f = 0; f < F; ++f) acc[f] += weight[k] * row[f];
            }
          }
          float* o = out + n * L * F + l * F;
          for (int f = 0; f < F; ++f) o[f] = acc[f];
        }
      }
    }
  }
}

// One (level, sub-grid) job per task, finest levels first (they miss the cache most). A job owns a disjoint
// slice of the table gradient, so the scatter needs no atomics; the point gradient, which every level adds
// to, goes into a per-thread buffer that is summed at the end.
template <int D, int F>
void backward_impl(const float* grad_out, const float* table, const float* coords, float* grad_table,
                   float* grad_coords, int64_t N, int64_t P, int64_t E,
                   const std::vector<Level>& levels) {
  const int64_t L = levels.size();
  const int threads = omp_get_max_threads();
  const int64_t stride = N * P * D;
  std::vector<float> buffers(grad_coords ? static_cast<size_t>(threads) * stride : 0, 0.f);
#pragma omp parallel
  {
    flush_denormals();
    float* mine = grad_coords ? buffers.data() + omp_get_thread_num() * stride : nullptr;
#pragma omp for schedule(dynamic)
    for (int64_t job = 0; job < L * P; ++job) {
      const int64_t l = L - 1 - job / P, p = job % P;
      const Level lv = levels[l];
      const float scale = static_cast<float>(lv.resolution - 1);
      const float* rows = table + (p * E + lv.offset) * F;
      float* grad_rows = grad_table ? grad_table + (p * E + lv.offset) * F : nullptr;
      int64_t index[1 << D];
      float weight[1 << D], frac[D];
      for (int64_t n = 0; n < N; ++n) {
        if (!corners<D>(coords + (n * P + p) * D, lv, index, weight, frac)) continue;
        const float* g = grad_out + n * L * F + l * F;
        float grad[D] = {0.f};
        for (int k = 0; k < (1 << D); ++k) {
          if (grad_rows) {
            float* row = grad_rows + index[k] * F;
            for (int f = 0; f < F; ++f) row[f] += weight[k] * g[f];
          }
          if (mine) {
            const float* row = rows + index[k] * F;
            float dot = 0.f;
            for (int f = 0; f < F; ++f) dot += g[f] * row[f];
            // d weight_k / d frac_d: the other axes' factors, signed by the corner's bit on axis d.
            for (int d = 0; d < D; ++d) {
              float dw = ((k >> d) & 1) ? dot : -dot;
              for (int e = 0; e < D; ++e)
                if (e != d) dw *= ((k >> e) & 1) ? frac[e] : 1.f - frac[e];
              grad[d] += dw;
            }
          }
        }
        if (mine)
          for (int d = 0; d < D; ++d) mine[(n * P + p) * D + d] += scale * grad[d];
      }
    }
    if (grad_coords) {
#pragma omp for schedule(static)
      for (int64_t i = 0; i < stride; ++i) {
        float sum = 0.f;
        for (int t = 0; t < threads; ++t) sum += buffers[t * stride + i];
        grad_coords[i] = sum;
      }
    }
  }
}

torch::Tensor forward(torch::Tensor table, torch::Tensor coords, torch::Tensor resolution,
                      torch::Tensor offset, torch::Tensor size) {
  check_inputs(table, coords);
  table = table.contiguous();
  coords = coords.contiguous();
  const int64_t N = coords.size(0), P = coords.size(1), D = coords.size(2);
  const int64_t E = table.size(1), F = table.size(2);
  const auto levels = make_levels(resolution, offset, size, D);
  auto out = torch::empty({N, static_cast<int64_t>(levels.size()) * F}, table.options());
  dispatch(D, F, [&](auto d, auto f) {
    forward_impl<decltype(d)::value, decltype(f)::value>(table.data_ptr<float>(), coords.data_ptr<float>(),
                                                         out.data_ptr<float>(), N, P, E, levels);
  });
  return out;
}

std::vector<torch::Tensor> backward(torch::Tensor grad_out, torch::Tensor table, torch::Tensor coords,
                                    torch::Tensor resolution, torch::Tensor offset, torch::Tensor size,
                                    bool need_table, bool need_coords) {
  check_inputs(table, coords);
  grad_out = grad_out.contiguous();
  table = table.contiguous();
  coords = coords.contiguous();
  const int64_t N = coords.size(0), P = coords.size(1), D = coords.size(2);
  const int64_t E = table.size(1), F = table.size(2);
  const auto levels = make_levels(resolution, offset, size, D);
  torch::Tensor grad_table, grad_coords;
  if (need_table) grad_table = torch::zeros_like(table);
  if (need_coords) grad_coords = torch::empty_like(coords);
  float* gt = need_table ? grad_table.data_ptr<float>() : nullptr;
  float* gc = need_coords ? grad_coords.data_ptr<float>() : nullptr;
  dispatch(D, F, [&](auto d, auto f) {
    backward_impl<decltype(d)::value, decltype(f)::value>(grad_out.data_ptr<float>(), table.data_ptr<float>(),
                                                          coords.data_ptr<float>(), gt, gc, N, P, E, levels);
  });
  return {grad_table, grad_coords};
}

}  // namespace

PYBIND11_MODULE(TORCH_EXTENSION_NAME, m) {
  m.def("forward", &forward, "hash grid forward (CPU)");
  m.def("backward", &backward, "hash grid backward (CPU)");
}
