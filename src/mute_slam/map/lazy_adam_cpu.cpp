// Lazy Adam's step on the rows of a row-sparse gradient, in place (see lazy_adam.py, which is the specification
// and the fallback): one pass over the touched rows, where the pure-PyTorch step gathers and scatters the
// parameter and both moments (six passes).
#include <torch/extension.h>
#include <omp.h>
#include <cmath>

namespace {

// param, exp_avg, exp_avg_sq: (R, C) contiguous float32; rows (nnz,) distinct row indices; values (nnz, C).
void step(torch::Tensor param, torch::Tensor exp_avg, torch::Tensor exp_avg_sq, torch::Tensor rows,
          torch::Tensor values, double lr, double beta1, double beta2, double eps, double step) {
  TORCH_CHECK(param.is_contiguous() && exp_avg.is_contiguous() && exp_avg_sq.is_contiguous() &&
                  values.is_contiguous() && rows.is_contiguous(), "lazy_adam_cpu: contiguous tensors only");
  TORCH_CHECK(param.scalar_type() == torch::kFloat32 && values.scalar_type() == torch::kFloat32 &&
                  rows.scalar_type() == torch::kInt64, "lazy_adam_cpu: float32 values, int64 rows");
  const int64_t nnz = rows.size(0), C = values.size(1);
  float* p = param.data_ptr<float>();
  float* m = exp_avg.data_ptr<float>();
  float* v = exp_avg_sq.data_ptr<float>();
  const float* g = values.data_ptr<float>();
  const int64_t* r = rows.data_ptr<int64_t>();
  // Adam's formula as torch's single-tensor step computes it.
  const float b1 = beta1, b2 = beta2, e = eps;
  const float step_size = lr / (1.0 - std::pow(beta1, step));
  const float bias2_sqrt = std::sqrt(1.0 - std::pow(beta2, step));
  pybind11::gil_scoped_release release;
#pragma omp parallel for schedule(static)
  for (int64_t i = 0; i < nnz; ++i) {
    const int64_t base = r[i] * C;
    for (int64_t c = 0; c < C; ++c) {
      const float grad = g[i * C + c];
      float& mean = m[base + c];
      float& square = v[base + c];
      mean += (grad - mean) * (1.f - b1);
      square = square * b2 + (1.f - b2) * grad * grad;
      p[base + c] -= step_size * mean / (std::sqrt(square) / bias2_sqrt + e);
    }
  }
}

}  // namespace

PYBIND11_MODULE(TORCH_EXTENSION_NAME, m) { m.def("step", &step, "lazy Adam step on the given rows (CPU)"); }
