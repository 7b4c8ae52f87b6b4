#include "models/nn/network_spec.h"

#include <algorithm>

#include "absl/strings/str_cat.h"

namespace radsearch::nn {
namespace {

const char* ActivationCode(Activation a) {
  switch (a) {
    case Activation::kRelu:
      return "r";
    case Activation::kSigmoid:
      return "s";
    case Activation::kLinear:
      return "";
  }
  return "?";
}

bool ValidActivation(Activation a) {
  return a == Activation::kLinear || a == Activation::kRelu || a == Activation::kSigmoid;
}

// The output shape of each layer in turn, as the network builds them (QNetwork::Create),
// with the parameters each one adds.
template <typename Visit>
void ForEachLayer(const NetworkSpec& spec, Visit visit) {
  std::int64_t h = spec.input_height;
  std::int64_t w = spec.input_width;
  std::int64_t c = spec.input_channels;
  for (const ConvSpec& conv : spec.convs) {
    visit(h * w * conv.filters, conv.filters * 9 * c + conv.filters);
    c = conv.filters;
    if (conv.pool) {
      h /= 2;
      w /= 2;
    }
  }
  for (const DenseSpec& d : spec.dense) {
    visit(std::int64_t{d.units}, d.units * h * w * c + d.units);
    h = w = 1;
    c = d.units;
  }
  visit(std::int64_t{spec.num_actions}, spec.num_actions * h * w * c + spec.num_actions);
}

}  // namespace

std::int64_t NetworkSpec::ParamCount() const {
  std::int64_t total = 0;
  ForEachLayer(*this, [&total](std::int64_t, std::int64_t params) { total += params; });
  return total + move_features;
}

std::int64_t NetworkSpec::LargestLayerOutput() const {
  std::int64_t largest = std::int64_t{input_height} * input_width * input_channels;
  ForEachLayer(*this,
               [&largest](std::int64_t out, std::int64_t) { largest = std::max(largest, out); });
  return largest;
}

absl::Status NetworkSpec::Validate() const {
  if (input_channels < 1 || input_channels > 64 || input_height < 2 || input_height > 130 ||
      input_width < 2 || input_width > 130) {
    return absl::InvalidArgumentError(absl::StrCat("network input ", input_height, "x", input_width,
                                                   "x", input_channels, " is out of range"));
  }
  int h = input_height;
  int w = input_width;
  for (const ConvSpec& c : convs) {
    if (c.filters < 1 || c.filters > 1024 || !ValidActivation(c.activation)) {
      return absl::InvalidArgumentError("a convolution has a bad filter count or activation");
    }
    if (c.pool) {
      if (h < 2 || w < 2) return absl::InvalidArgumentError("pooling below 2 x 2");
      h /= 2;
      w /= 2;
    }
  }
  for (const DenseSpec& d : dense) {
    if (d.units < 1 || d.units > 4096 || !ValidActivation(d.activation)) {
      return absl::InvalidArgumentError("a dense layer has a bad unit count or activation");
    }
  }
  if (num_actions < 1 || num_actions > 64) {
    return absl::InvalidArgumentError("num_actions must be 1..64");
  }
  if (view == InputView::kDetectorWindow) {
    if (input_width != input_height || input_channels != kDetectorWindowPlanes) {
      return absl::InvalidArgumentError(
          absl::StrCat("a detector window must be square with ", kDetectorWindowPlanes, " planes"));
    }
    if (window_cell < 1 || window_cell > 16) {
      return absl::InvalidArgumentError("a detector window's cell must be 1..16 nodes");
    }
    if (move_features < 0 || move_features > 1) {
      return absl::InvalidArgumentError("a detector window takes 0 or 1 move features");
    }
  } else if (view != InputView::kWholeArea) {
    return absl::InvalidArgumentError("unknown input view");
  } else if (move_features != 0) {
    return absl::InvalidArgumentError("only a detector window takes move features");
  }
  if (const std::int64_t n = ParamCount(); n > kMaxParams) {
    return absl::InvalidArgumentError(
        absl::StrCat("the network has ", n, " parameters, more than the ", kMaxParams, " allowed"));
  }
  if (const std::int64_t n = LargestLayerOutput(); n > kMaxLayerOutput) {
    return absl::InvalidArgumentError(absl::StrCat("a layer of the network outputs ", n,
                                                   " values, more than the ", kMaxLayerOutput,
                                                   " allowed"));
  }
  return absl::OkStatus();
}

std::string NetworkSpec::ToString() const {
  std::string s = absl::StrCat(input_height, "x", input_width, "x", input_channels);
  if (view == InputView::kDetectorWindow) s = absl::StrCat("window ", s, "/", window_cell);
  for (const ConvSpec& c : convs) {
    absl::StrAppend(&s, " c", c.filters, ActivationCode(c.activation), c.pool ? " p" : "");
  }
  for (const DenseSpec& d : dense) absl::StrAppend(&s, " d", d.units, ActivationCode(d.activation));
  absl::StrAppend(&s, " d", num_actions);
  if (move_features > 0) absl::StrAppend(&s, " +f", move_features);
  return s;
}

bool operator==(const NetworkSpec& a, const NetworkSpec& b) { return a.ToString() == b.ToString(); }

}  // namespace radsearch::nn
