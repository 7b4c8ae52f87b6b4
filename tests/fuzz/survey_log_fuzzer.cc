// The survey log reader (client::ReadSurvey, ParseSurveyLogHeader): any text is a walk or a
// refusal on a 10 x 10 area, never a crash.
#include <sstream>

#include "client/survey_log.h"
#include "tests/fuzz/fuzz_target.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::istringstream in(text);
  static const radsearch::Area area = radsearch::Area::Empty(10, 10);
  radsearch::client::ReadSurvey(in, "fuzz.log", area, 1.0).IgnoreError();
  radsearch::client::ParseSurveyLogHeader(text.substr(0, text.find('\n'))).IgnoreError();
  return 0;
}

namespace radsearch::fuzz {

std::vector<std::string> Seeds() {
  client::SurveySettings s;
  s.area_hash = Area::Empty(10, 10).Hash();
  s.policy = "bayes";
  s.intensity_range = {50, 2000};
  std::string log = client::SurveyLogHeader(s) + "\n";
  log += client::FormatMeasurementLine({{0, 0}, 31, 1}) + "\n";
  log += client::FormatMeasurementLine({{1, 0}, 40, 1.5}) + "\n";
  return {log, "0,0 12\n0,1 30 2\n# a comment\n\n1,1 7\n"};
}

}  // namespace radsearch::fuzz
