#pragma once
// Torch building blocks. Included only by learning/*.cpp and the learning tests: everything else
// sees the torch-free facades (low_level.h).
#include <torch/torch.h>

#include <vector>

namespace dgrl {

// Linear-ReLU stack; no activation after the last layer.
torch::nn::Sequential make_mlp(int in, const std::vector<int>& hidden, int out);

// Polyak update target <- (1 - tau) * target + tau * source, parameter by parameter.
void soft_update(torch::nn::Module& target, const torch::nn::Module& source, double tau);
// target <- source exactly
void hard_update(torch::nn::Module& target, const torch::nn::Module& source);

// rows x cols float tensor viewing (a copy of) host data
torch::Tensor to_tensor(const std::vector<float>& v, int rows, int cols);
torch::Tensor to_tensor(const double* v, int rows, int cols);

}  // namespace dgrl
