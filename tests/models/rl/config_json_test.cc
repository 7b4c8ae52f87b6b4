#include "models/rl/config_json.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace radsearch::rl {
namespace {

TEST(ConfigJsonTest, SpecsRoundTripWithTheirView) {
  nn::NetworkSpec whole;
  EXPECT_EQ(SpecFromJson(SpecToJson(whole)), whole);
  nn::NetworkSpec window;
  window.view = nn::InputView::kDetectorWindow;
  window.input_channels = nn::NetworkSpec::kDetectorWindowPlanes;
  window.input_width = window.input_height = 16;
  window.window_cell = 3;
  const nn::NetworkSpec back = SpecFromJson(SpecToJson(window));
  EXPECT_EQ(back, window);
  EXPECT_EQ(back.view, nn::InputView::kDetectorWindow);
  EXPECT_EQ(back.window_cell, 3);
  EXPECT_EQ(SpecToJson(window)["view"], "detector_window");
}

TEST(ConfigJsonTest, AnUnknownViewIsRefused) {
  EXPECT_THROW(SpecFromJson({{"view", "panorama"}}), std::invalid_argument);
}

TEST(ConfigJsonTest, TheReaderNamesUnknownKeys) {
  const nlohmann::json j = {{"a", 1}, {"typo", 2}};
  Reader r(j);
  int a = 0;
  r.Get("a", &a);
  EXPECT_EQ(a, 1);
  const absl::Status s = r.Unknown("outer.");
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("outer.typo"), std::string::npos) << s;
  r.Known("typo");
  EXPECT_TRUE(r.Unknown("").ok());
}

}  // namespace
}  // namespace radsearch::rl
