#pragma once
// HRAC's contrastive adjacency loss over a batch of embedding pairs and its gradient with
// respect to both embeddings, as plain loops in place of the autograd graph of
//   d = sqrt(sum_j (ea - eb)^2 + 1e-12),  loss = mean(lab relu(d - m+) + (1 - lab) relu(m- - d)).
// Why: at 64 rows its ~15 small ops and as many backward nodes cost more than their arithmetic
// (bench/results/hrac_cost.md). Each step is the float operation that libtorch runs for that
// expression and its backward formulas, and the two reductions (a row's sum of squares, the
// batch mean) are libtorch's own kernels, so the loss and the gradients have the graph's bits
// (tests/learning/hrac_adjacency_test.cpp pins them). No FMA contraction can merge two of the
// roundings: the build targets baseline x86-64, and each product below is either exact (by 2)
// or stands alone. Included only by learning/hrac.cpp.
#include <torch/torch.h>

#include <cmath>
#include <vector>

namespace dgrl {

// The loss of rows pairs (ea, eb: rows x dim, contiguous float; lab and unlab: 0/1 labels and
// their complements), and its gradients *grad_a, *grad_b (fresh rows x dim tensors).
inline float contrastive_loss(const torch::Tensor& ea, const torch::Tensor& eb, const float* lab,
                              const float* unlab, double margin_pos, double margin_neg,
                              torch::Tensor* grad_a, torch::Tensor* grad_b) {
  const int64_t rows = ea.size(0), dim = ea.size(1);
  const float* pa = ea.data_ptr<float>();
  const float* pb = eb.data_ptr<float>();
  // libtorch casts a double scalar to the tensor's float before the operation
  const float mp = static_cast<float>(margin_pos), mn = static_cast<float>(margin_neg);
  const float eps = static_cast<float>(1e-12);
  torch::Tensor diff = torch::empty({rows, dim}), sq = torch::empty({rows, dim});
  float* pd = diff.data_ptr<float>();
  float* ps = sq.data_ptr<float>();
  for (int64_t i = 0; i < rows * dim; ++i) {
    pd[i] = pa[i] - pb[i];
    ps[i] = pd[i] * pd[i];  // pow(2) is x * x
  }
  const torch::Tensor sum = sq.sum(1);
  const float* pu = sum.data_ptr<float>();
  torch::Tensor terms = torch::empty({rows});
  float* pt = terms.data_ptr<float>();
  std::vector<float> d(rows), r1(rows), r2(rows);
  for (int64_t r = 0; r < rows; ++r) {
    d[r] = std::sqrt(pu[r] + eps);
    const float x1 = d[r] - mp, x2 = mn - d[r];
    r1[r] = x1 < 0.f ? 0.f : x1;  // relu as clamp_min: -0 and NaN pass
    r2[r] = x2 < 0.f ? 0.f : x2;
    pt[r] = lab[r] * r1[r] + unlab[r] * r2[r];
  }
  const torch::Tensor mean = terms.mean();
  const float loss = *mean.data_ptr<float>();
  // backward: mean hands each term 1 / rows; mul by the label; relu's threshold_backward
  // (0 where its output <= 0); the second branch's rsub negates; the two meet at d by one add;
  // sqrt's grad / (2 d); the row sum broadcasts; pow's grad * (2 x); the difference hands +g to
  // ea and -g to eb.
  const float g_term = 1.f / static_cast<float>(rows);
  *grad_a = torch::empty({rows, dim});
  *grad_b = torch::empty({rows, dim});
  float* ga = grad_a->data_ptr<float>();
  float* gb = grad_b->data_ptr<float>();
  for (int64_t r = 0; r < rows; ++r) {
    const float g1 = r1[r] <= 0.f ? 0.f : g_term * lab[r];
    const float g2 = r2[r] <= 0.f ? 0.f : g_term * unlab[r];
    const float g_d = g1 + -g2;
    const float g_sum = g_d / (2.f * d[r]);
    for (int64_t j = 0; j < dim; ++j) {
      const int64_t i = r * dim + j;
      const float g = g_sum * (2.f * pd[i]);
      ga[i] = g;
      gb[i] = -g;
    }
  }
  return loss;
}

}  // namespace dgrl
