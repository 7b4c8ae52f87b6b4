// The architecture of a Q-network, as stored in its model file.
#ifndef RADSEARCH_MODELS_NN_NETWORK_SPEC_H_
#define RADSEARCH_MODELS_NN_NETWORK_SPEC_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"

namespace radsearch::nn {

enum class Activation : int { kLinear = 0, kRelu = 1, kSigmoid = 2 };

// What the input planes show.
enum class InputView : int {
  // The whole area, bordered by a node of wall on each side, at the lower-left of planes
  // of input_width x input_height (a smaller area is padded with wall; a larger one cannot
  // be searched): the authors' input.
  kWholeArea = 0,
  // A window of input_width x input_height centred on the detector, at any area size: the
  // detector's neighbourhood node by node, and beside it the same window with cells of
  // window_cell x window_cell nodes summarising the area around (DetectorWindow,
  // models/policy/detector_window.h). The network then costs the same on every area.
  kDetectorWindow = 1,
};

struct ConvSpec {
  int filters = 8;  // 3 x 3 kernels, same padding.
  Activation activation = Activation::kRelu;
  bool pool = false;  // 2 x 2 max pool after the activation.
};

struct DenseSpec {
  int units = 16;
  Activation activation = Activation::kSigmoid;
};

// Defaults are the authors' network: 12 x 12 x 3 -> conv 8 + ReLU -> pool -> conv 16 + ReLU
// -> dense 16 sigmoid -> dense 8 sigmoid -> dense 4 linear.
struct NetworkSpec {
  int input_channels = 3;
  // The planes: the area and a border of kInputBorder nodes on each side.
  static constexpr int kInputBorder = 1;
  int input_height = 12;
  int input_width = 12;
  std::vector<ConvSpec> convs = {{8, Activation::kRelu, true}, {16, Activation::kRelu, false}};
  std::vector<DenseSpec> dense = {{16, Activation::kSigmoid}, {8, Activation::kSigmoid}};
  int num_actions = 4;  // Final linear layer.
  InputView view = InputView::kWholeArea;
  int window_cell = 4;  // kDetectorWindow: nodes per side of a coarse cell (1..16).
  // kDetectorWindow: 0, or 1 for a learned weight on each move's change of the posterior-
  // expected path length to the source (DqnPolicy::MoveFeatures), added to the move's score.
  // It is the last parameter; QNetwork::Forward leaves it to the caller (MoveFeatureWeight).
  int move_features = 0;
  // kDetectorWindow: the largest area side it searches (sim's Area::kMaxSide).
  static constexpr int kWindowMaxAreaSide = 64;

  int input_size() const { return input_channels * input_height * input_width; }
  // The largest area the input holds, in nodes.
  int max_area_width() const {
    return view == InputView::kDetectorWindow ? kWindowMaxAreaSide : input_width - 2 * kInputBorder;
  }
  int max_area_height() const {
    return view == InputView::kDetectorWindow ? kWindowMaxAreaSide
                                              : input_height - 2 * kInputBorder;
  }
  // Bounds on a whole network, so that a crafted model file cannot make a reader allocate
  // without limit: parameters (64 MiB of float32) and the values of any one layer's output.
  static constexpr std::int64_t kMaxParams = std::int64_t{1} << 24;
  static constexpr std::int64_t kMaxLayerOutput = std::int64_t{1} << 22;
  // Counted in 64 bits from the spec alone, before anything is allocated.
  std::int64_t ParamCount() const;
  std::int64_t LargestLayerOutput() const;
  // Sizes in range (1..1024 channels/units, 2..130 input side, a 2 x 2 pool only on an
  // even-sized input), the bounds above, and for kDetectorWindow a square window of
  // kDetectorWindowPlanes planes and a cell of 1..16 nodes.
  absl::Status Validate() const;
  // A one-line description such as "12x12x3 c8r p c16r d16s d8s d4"; a detector window
  // shows as "window 16x16x8/4 ..." (side, planes, cell).
  std::string ToString() const;

  // The planes of a kDetectorWindow input (DetectorWindow::kPlanes).
  static constexpr int kDetectorWindowPlanes = 8;

  friend bool operator==(const NetworkSpec& a, const NetworkSpec& b);
};

}  // namespace radsearch::nn

#endif  // RADSEARCH_MODELS_NN_NETWORK_SPEC_H_
