// Multi-resolution hash grid (Instant-NGP) for P sub-grids of dimension D whose outputs are summed:
// the tri-plane encoder is P=3, D=2 and the 3-D grid ablation P=1, D=3.
//
// Layout (shared with mute_slam/encoding/layout.py, which is the specification):
//   table  (P, E, F) float32: level l occupies rows [offset[l], offset[l] + size[l]) of every sub-grid.
//   coords (N, P, D) float32: normalised coordinates in [0, 1]; a point outside gets zeros and no gradient.
//   level l has R = resolution[l] vertices per axis; x = u * (R - 1), cell = clamp(floor(x), 0, R - 2).
//   dense levels (R^D <= size) index i + R j + R^2 k; hashed ones (i ^ j*2654435761 ^ k*805459861) mod size.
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
#include <vector>

namespace {

constexpr int kMaxFeatures = 8;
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
    int64_t c = static_cast<int64_t>(std::floor(x));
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
    index[k] = lv.hashed ? static_cast<int64_t>(hash % static_cast<uint64_t>(lv.size)) : dense % lv.size;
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
  TORCH_CHECK(table.size(2) <= kMaxFeatures, "hash_grid_cpu: at most 8 features per level");
}

template <int D>
void forward_impl(const float* table, const float* coords, float* out, int64_t N, int64_t P, int64_t E,
                  int64_t F, const std::vector<Level>& levels) {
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
          float acc[kMaxFeatures] = {0.f};
          for (int64_t p = 0; p < P; ++p) {
            if (!corners<D>(coords + (n * P + p) * D, lv, index, weight, frac)) continue;
            const float* base = table + (p * E + lv.offset) * F;
            for (int k = 0; k < (1 << D); ++k) {
              const float* row = base + index[k] * F;
              for (int64_t f = 0; f < F; ++f) acc[f] += weight[k] * row[f];
            }
          }
          float* o = out + n * L * F + l * F;
          for (int64_t f = 0; f < F; ++f) o[f] = acc[f];
        }
      }
    }
  }
}

template <int D>
void backward_table_impl(const float* grad_out, const float* coords, float* grad_table, int64_t N,
                         int64_t P, int64_t E, int64_t F, const std::vector<Level>& levels) {
  const int64_t L = levels.size();
#pragma omp parallel
  {
    flush_denormals();
    // Finest levels first: they are the most expensive jobs (more cache misses).
#pragma omp for schedule(dynamic)
    for (int64_t job = 0; job < L * P; ++job) {
      const int64_t l = L - 1 - job / P, p = job % P;
      const Level lv = levels[l];
      float* base = grad_table + (p * E + lv.offset) * F;
      int64_t index[1 << D];
      float weight[1 << D], frac[D];
      for (int64_t n = 0; n < N; ++n) {
        if (!corners<D>(coords + (n * P + p) * D, lv, index, weight, frac)) continue;
        const float* g = grad_out + n * L * F + l * F;
        for (int k = 0; k < (1 << D); ++k) {
          float* row = base + index[k] * F;
          for (int64_t f = 0; f < F; ++f) row[f] += weight[k] * g[f];
        }
      }
    }
  }
}

template <int D>
void backward_coords_impl(const float* grad_out, const float* table, const float* coords,
                          float* grad_coords, int64_t N, int64_t P, int64_t E, int64_t F,
                          const std::vector<Level>& levels) {
  const int64_t L = levels.size();
#pragma omp parallel
  {
    flush_denormals();
#pragma omp for schedule(static)
    for (int64_t n = 0; n < N; ++n) {
      int64_t index[1 << D];
      float weight[1 << D], frac[D];
      for (int64_t p = 0; p < P; ++p) {
        float grad[D] = {0.f};
        for (int64_t l = 0; l < L; ++l) {
          const Level lv = levels[l];
          if (!corners<D>(coords + (n * P + p) * D, lv, index, weight, frac)) break;
          const float* g = grad_out + n * L * F + l * F;
          const float* base = table + (p * E + lv.offset) * F;
          const float scale = static_cast<float>(lv.resolution - 1);
          for (int k = 0; k < (1 << D); ++k) {
            const float* row = base + index[k] * F;
            float dot = 0.f;
            for (int64_t f = 0; f < F; ++f) dot += g[f] * row[f];
            // d weight_k / d frac_d: the product of the other axes' factors, signed by the corner bit.
            for (int d = 0; d < D; ++d) {
              float dw = ((k >> d) & 1) ? 1.f : -1.f;
              for (int e = 0; e < D; ++e) {
                if (e == d) continue;
                dw *= ((k >> e) & 1) ? frac[e] : 1.f - frac[e];
              }
              grad[d] += scale * dw * dot;
            }
          }
        }
        for (int d = 0; d < D; ++d) grad_coords[(n * P + p) * D + d] = grad[d];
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
  if (D == 2)
    forward_impl<2>(table.data_ptr<float>(), coords.data_ptr<float>(), out.data_ptr<float>(), N, P, E, F, levels);
  else if (D == 3)
    forward_impl<3>(table.data_ptr<float>(), coords.data_ptr<float>(), out.data_ptr<float>(), N, P, E, F, levels);
  else
    TORCH_CHECK(false, "hash_grid_cpu: D must be 2 or 3");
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
  if (need_table) {
    grad_table = torch::zeros_like(table);
    if (D == 2)
      backward_table_impl<2>(grad_out.data_ptr<float>(), coords.data_ptr<float>(), grad_table.data_ptr<float>(),
                             N, P, E, F, levels);
    else
      backward_table_impl<3>(grad_out.data_ptr<float>(), coords.data_ptr<float>(), grad_table.data_ptr<float>(),
                             N, P, E, F, levels);
  }
  if (need_coords) {
    grad_coords = torch::empty_like(coords);
    if (D == 2)
      backward_coords_impl<2>(grad_out.data_ptr<float>(), table.data_ptr<float>(), coords.data_ptr<float>(),
                              grad_coords.data_ptr<float>(), N, P, E, F, levels);
    else
      backward_coords_impl<3>(grad_out.data_ptr<float>(), table.data_ptr<float>(), coords.data_ptr<float>(),
                              grad_coords.data_ptr<float>(), N, P, E, F, levels);
  }
  return {grad_table, grad_coords};
}

}  // namespace

PYBIND11_MODULE(TORCH_EXTENSION_NAME, m) {
  m.def("forward", &forward, "hash grid forward (CPU)");
  m.def("backward", &backward, "hash grid backward (CPU)");
}
