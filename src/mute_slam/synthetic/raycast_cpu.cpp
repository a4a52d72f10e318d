// First hits of rays against the synthetic scenes' primitives: axis-aligned boxes, upright cylinders
// and spheres. The same analytic tests as mute_slam/synthetic/primitives.py (the reference), one ray per
// loop iteration, OpenMP over rays.
//
// Inputs (float32, contiguous): origins (R, 3), directions (R, 3), box lo/hi (B, 3), cylinder centre (C, 2),
// radius (C), z (C, 2), sphere centre (S, 3), radius (S). Output: t (R) (inf = miss), normal (R, 3), index (R)
// int64 over boxes, then cylinders, then spheres (-1 = miss).
#include <torch/extension.h>
#include <omp.h>
#include <cmath>
#include <limits>
#include <vector>

namespace {

constexpr float kEps = 1e-6f;
constexpr float kInf = std::numeric_limits<float>::infinity();

struct Hit {
  float t = kInf;
  float n[3] = {0.f, 0.f, 0.f};
  int64_t index = -1;
};

inline float safe_inverse(float d) { return 1.f / (d == 0.f ? 1e-12f : d); }
// Plain comparisons: std::fmin/fmax handle NaN and compile to library calls, 5x slower here.
inline float min2(float a, float b) { return a < b ? a : b; }
inline float max2(float a, float b) { return a > b ? a : b; }

inline void boxes(const float* o, const float* d, const float* lo, const float* hi, int64_t B, Hit& hit) {
  const float inv[3] = {safe_inverse(d[0]), safe_inverse(d[1]), safe_inverse(d[2])};
  for (int64_t b = 0; b < B; ++b) {
    float t_near = -kInf, t_far = kInf;
    int axis = 0;
    for (int a = 0; a < 3; ++a) {
      const float t0 = (lo[b * 3 + a] - o[a]) * inv[a], t1 = (hi[b * 3 + a] - o[a]) * inv[a];
      const float near = min2(t0, t1), far = max2(t0, t1);
      if (near > t_near) { t_near = near; axis = a; }
      t_far = min2(t_far, far);
    }
    if (t_near <= t_far && t_near > kEps && t_near < hit.t) {
      hit.t = t_near;
      hit.n[0] = hit.n[1] = hit.n[2] = 0.f;
      hit.n[axis] = d[axis] > 0 ? -1.f : (d[axis] < 0 ? 1.f : 0.f);
      hit.index = b;
    }
  }
}

inline void cylinders(const float* o, const float* d, const float* centre, const float* radius, const float* z,
                      int64_t C, int64_t offset, Hit& hit) {
  for (int64_t c = 0; c < C; ++c) {
    const float ox = o[0] - centre[c * 2], oy = o[1] - centre[c * 2 + 1], r2 = radius[c] * radius[c];
    const float a = max2(d[0] * d[0] + d[1] * d[1], 1e-12f), b = 2 * (ox * d[0] + oy * d[1]);
    const float disc = b * b - 4 * a * (ox * ox + oy * oy - r2);
    if (disc >= 0) {
      const float t = (-b - std::sqrt(disc)) / (2 * a), zs = o[2] + t * d[2];
      if (t > kEps && zs >= z[c * 2] && zs <= z[c * 2 + 1] && t < hit.t) {
        const float px = ox + t * d[0], py = oy + t * d[1], len = std::sqrt(px * px + py * py);
        hit.t = t;
        hit.n[0] = px / len; hit.n[1] = py / len; hit.n[2] = 0.f;
        hit.index = offset + c;
      }
    }
    const float dz = d[2] == 0.f ? 1e-12f : d[2];
    for (int cap = 0; cap < 2; ++cap) {
      const float t = (z[c * 2 + cap] - o[2]) / dz, px = ox + t * d[0], py = oy + t * d[1];
      if (t > kEps && px * px + py * py <= r2 && t < hit.t) {
        hit.t = t;
        hit.n[0] = hit.n[1] = 0.f; hit.n[2] = cap ? 1.f : -1.f;
        hit.index = offset + c;
      }
    }
  }
}

inline void spheres(const float* o, const float* d, const float* centre, const float* radius, int64_t S,
                    int64_t offset, Hit& hit) {
  const float a = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
  for (int64_t s = 0; s < S; ++s) {
    const float px = o[0] - centre[s * 3], py = o[1] - centre[s * 3 + 1], pz = o[2] - centre[s * 3 + 2];
    const float b = 2 * (px * d[0] + py * d[1] + pz * d[2]);
    const float disc = b * b - 4 * a * (px * px + py * py + pz * pz - radius[s] * radius[s]);
    if (disc < 0) continue;
    const float t = (-b - std::sqrt(disc)) / (2 * a);
    if (t > kEps && t < hit.t) {
      float n[3] = {px + t * d[0], py + t * d[1], pz + t * d[2]};
      const float len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      hit.t = t;
      for (int k = 0; k < 3; ++k) hit.n[k] = n[k] / len;
      hit.index = offset + s;
    }
  }
}

std::vector<torch::Tensor> raycast(torch::Tensor origins, torch::Tensor directions, torch::Tensor box_lo,
                                   torch::Tensor box_hi, torch::Tensor cyl_centre, torch::Tensor cyl_radius,
                                   torch::Tensor cyl_z, torch::Tensor sph_centre, torch::Tensor sph_radius) {
  for (auto* t : {&origins, &directions, &box_lo, &box_hi, &cyl_centre, &cyl_radius, &cyl_z, &sph_centre, &sph_radius}) {
    TORCH_CHECK(t->device().is_cpu() && t->scalar_type() == torch::kFloat32, "raycast_cpu: CPU float32 tensors");
    *t = t->contiguous();
  }
  const int64_t R = directions.size(0), B = box_lo.size(0), C = cyl_radius.size(0), S = sph_radius.size(0);
  const bool shared = origins.size(0) == 1;
  auto t_out = torch::empty({R}, directions.options());
  auto n_out = torch::empty({R, 3}, directions.options());
  auto i_out = torch::empty({R}, directions.options().dtype(torch::kInt64));
  const float *o = origins.data_ptr<float>(), *dirs = directions.data_ptr<float>();
  float *tp = t_out.data_ptr<float>(), *np = n_out.data_ptr<float>();
  int64_t* ip = i_out.data_ptr<int64_t>();
  // Raw pointers hoisted out of the loop: data_ptr<T>() type-checks on every call.
  const float *lo = box_lo.data_ptr<float>(), *hi = box_hi.data_ptr<float>();
  const float *cc = cyl_centre.data_ptr<float>(), *cr = cyl_radius.data_ptr<float>(), *cz = cyl_z.data_ptr<float>();
  const float *sc = sph_centre.data_ptr<float>(), *sr = sph_radius.data_ptr<float>();
#pragma omp parallel for schedule(static)
  for (int64_t r = 0; r < R; ++r) {
    const float* ro = shared ? o : o + r * 3;
    const float* rd = dirs + r * 3;
    Hit hit;
    boxes(ro, rd, lo, hi, B, hit);
    cylinders(ro, rd, cc, cr, cz, C, B, hit);
    spheres(ro, rd, sc, sr, S, B + C, hit);
    tp[r] = hit.t;
    for (int k = 0; k < 3; ++k) np[r * 3 + k] = hit.n[k];
    ip[r] = hit.index;
  }
  return {t_out, n_out, i_out};
}

}  // namespace

PYBIND11_MODULE(TORCH_EXTENSION_NAME, m) { m.def("raycast", &raycast, "first hits of rays (CPU)"); }
