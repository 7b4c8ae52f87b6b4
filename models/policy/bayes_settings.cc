#include "models/policy/bayes_settings.h"

#include "absl/strings/str_cat.h"

namespace radsearch {
namespace {

constexpr double kLarge = 1e9;
using Kind = PolicySetting::Kind;

}  // namespace

std::vector<PolicySetting> BayesSettings() {
  // The defaults are read off the options, so that the help cannot drift from them.
  const BayesPolicy::Options d;
  return {
      {"distance-power",
       absl::StrCat("p of the power mean (E[D^p])^(1/p) it takes of the shortest-path length D to "
                    "the source's node (default ",
                    d.distance_power, ": the posterior-expected path)"),
       Kind::kNumber, 1.0, 100.0},
      {"power-signal-ratio",
       absl::StrCat("the power mean applies while the expected net signal at the detector exceeds "
                    "this many times the background, the plain mean below (default ",
                    d.power_signal_ratio, ")"),
       Kind::kNumber, 0.0, kLarge},
      {"no-lookahead",
       "take the posterior-expected path length (or its power mean) from each neighbour, "
       "without looking one measurement ahead to what the move after it is expected to lose",
       Kind::kFlag},
      {"spread-weight",
       absl::StrCat("weight of the source's expected spread after the next measurement (0 = "
                    "none; with --no-lookahead, the plain shortest-expected-path rule; default ",
                    d.spread_weight, ")"),
       Kind::kNumber, 0.0, kLarge},
      {"spread-signal-ratio",
       absl::StrCat("the spread term applies while the expected net signal at the detector is at "
                    "most this many times the background (default ",
                    d.spread_signal_ratio, ")"),
       Kind::kNumber, 0.0, kLarge},
      {"strong-spread-weight",
       absl::StrCat("weight of the spread term above that signal while the source's node is "
                    "still spread by more than one move (0 = none there; default ",
                    d.strong_spread_weight, ")"),
       Kind::kNumber, 0.0, kLarge},
      {"levels-sum",
       "sum each position's intensity over the posterior's levels even where the counts pin it "
       "more finely than a level (default: integrate such narrow peaks in closed form)",
       Kind::kFlag},
      {"intensity-levels",
       absl::StrCat("log-spaced intensity levels of the posterior, ", d.posterior.min_intensity_cps,
                    " to ", d.posterior.max_intensity_cps, " cps (default ",
                    d.posterior.intensity_levels, ")"),
       Kind::kInteger, 2.0, 1000.0},
      {"intensity-prior-power",
       absl::StrCat("power a of the intensity prior, proportional to I^a over the log-spaced "
                    "levels (0 = log-uniform in I, 1 = uniform in I; default ",
                    d.posterior.intensity_prior_power, ")"),
       Kind::kNumber, 0.0, 4.0},
      {"no-tour",
       "the rule alone everywhere: no tour to the places that see the most unseen mass while the "
       "posterior is spread",
       Kind::kFlag},
      {"see-ratio",
       absl::StrCat("tour: a target node sees the mass whose expected net rate there is at least "
                    "this many times the background (default ",
                    d.see_ratio, ")"),
       Kind::kNumber, 0.0, kLarge},
      {"hidden-mass",
       absl::StrCat("tour: applies only while walls hide at least this share of the posterior's "
                    "mass from the detector (default ",
                    d.hidden_mass, ")"),
       Kind::kNumber, 0.0, 1.0},
      {"local-mass",
       absl::StrCat("tour: the rule takes over once this share of the mass lies within "
                    "--local-moves moves of the most likely node (default ",
                    d.local_mass, ")"),
       Kind::kNumber, 0.0, 1.0},
      {"local-moves", absl::StrCat("tour: see --local-mass (default ", d.local_moves, ")"),
       Kind::kInteger, 0.0, 128.0},
      {"revisit-penalty",
       absl::StrCat("cost per earlier measurement at a move's node (loop breaker; default ",
                    d.revisit_penalty, ")"),
       Kind::kNumber, 0.0, kLarge},
  };
}

BayesPolicy::Options BayesOptionsFrom(const PolicySettings& given) {
  BayesPolicy::Options o;
  auto set = [&given](const char* name, double* field) {
    if (std::optional<double> v = SettingOf(given, name)) *field = *v;
  };
  set("distance-power", &o.distance_power);
  set("power-signal-ratio", &o.power_signal_ratio);
  set("spread-weight", &o.spread_weight);
  set("spread-signal-ratio", &o.spread_signal_ratio);
  set("strong-spread-weight", &o.strong_spread_weight);
  set("intensity-prior-power", &o.posterior.intensity_prior_power);
  set("revisit-penalty", &o.revisit_penalty);
  set("see-ratio", &o.see_ratio);
  set("local-mass", &o.local_mass);
  set("hidden-mass", &o.hidden_mass);
  if (std::optional<double> v = SettingOf(given, "local-moves")) {
    o.local_moves = static_cast<int>(*v);
  }
  if (SettingOf(given, "no-tour")) o.tour = false;
  if (SettingOf(given, "no-lookahead")) o.lookahead = false;
  if (SettingOf(given, "levels-sum")) o.posterior.narrow_peaks = false;
  if (std::optional<double> v = SettingOf(given, "intensity-levels")) {
    o.posterior.intensity_levels = static_cast<int>(*v);
  }
  return o;
}

}  // namespace radsearch
