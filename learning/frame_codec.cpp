#include "learning/frame_codec.h"

#include <cstring>

namespace dgrl {

namespace nn = torch::nn;

nn::Sequential make_frame_encoder(int channels, int px, int out) {
  const int cells = 64 * (px / 8) * (px / 8);
  return nn::Sequential(nn::Conv2d(nn::Conv2dOptions(channels, 32, 4).stride(2).padding(1)),
                        nn::ReLU(), nn::Conv2d(nn::Conv2dOptions(32, 64, 4).stride(2).padding(1)),
                        nn::ReLU(), nn::Conv2d(nn::Conv2dOptions(64, 64, 3).stride(2).padding(1)),
                        nn::ReLU(), nn::Flatten(), nn::Linear(cells, 256), nn::ReLU(),
                        nn::Linear(256, out));
}

FrameDecoderImpl::FrameDecoderImpl(int in, int channels, int px) : px_(px) {
  const int cells = 64 * (px / 8) * (px / 8);
  fc_ = register_module(
      "fc", nn::Sequential(nn::Linear(in, 256), nn::ReLU(), nn::Linear(256, cells), nn::ReLU()));
  conv_ = register_module(
      "conv",
      nn::Sequential(
          nn::ConvTranspose2d(nn::ConvTranspose2dOptions(64, 64, 4).stride(2).padding(1)),
          nn::ReLU(),
          nn::ConvTranspose2d(nn::ConvTranspose2dOptions(64, 32, 4).stride(2).padding(1)),
          nn::ReLU(),
          nn::ConvTranspose2d(nn::ConvTranspose2dOptions(32, channels, 4).stride(2).padding(1))));
}

torch::Tensor FrameDecoderImpl::forward(const torch::Tensor& z) {
  auto h = fc_->forward(z).reshape({z.size(0), 64, px_ / 8, px_ / 8});
  return torch::sigmoid(conv_->forward(h));
}

torch::Tensor frame_pixels(const uint8_t* frames, const std::vector<int>& idx, int views, int px) {
  const size_t fb = size_t(views) * px * px * 3;
  const int64_t n = int64_t(idx.size());
  auto out = torch::empty({n, views, px, px, 3}, torch::kUInt8);
  uint8_t* dst = out.data_ptr<uint8_t>();
  for (size_t i = 0; i < idx.size(); ++i)
    std::memcpy(dst + i * fb, frames + size_t(idx[i]) * fb, fb);
  // B x V x P x P x 3 -> B x (V 3) x P x P
  return out.permute({0, 1, 4, 2, 3})
      .reshape({n, 3 * views, px, px})
      .to(torch::kFloat32)
      .div(255.0);
}

}  // namespace dgrl
