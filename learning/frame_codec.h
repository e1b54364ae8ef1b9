#pragma once
// The conv encoder and deconv decoder of stacked camera views that learning/distractor_model.h
// and learning/probes.h share (architecture in distractor_model.h). Torch header: learning/*.cpp
// only.
#include <torch/torch.h>

namespace dgrl {

// channels x P x P (P a multiple of 8) -> out floats
torch::nn::Sequential make_frame_encoder(int channels, int px, int out);

// in floats -> channels x P x P in [0, 1]
class FrameDecoderImpl : public torch::nn::Module {
 public:
  FrameDecoderImpl(int in, int channels, int px);
  torch::Tensor forward(const torch::Tensor& z);

 private:
  int px_;
  torch::nn::Sequential fc_{nullptr}, conv_{nullptr};
};
TORCH_MODULE(FrameDecoder);

// samples idx of `frames` (each views x P x P x 3 bytes, back to back) -> B x 3 views x P x P
// floats in [0, 1]
torch::Tensor frame_pixels(const uint8_t* frames, const std::vector<int>& idx, int views, int px);

}  // namespace dgrl
