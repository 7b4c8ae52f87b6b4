// The Poisson likelihood of a search's measurements for one source position, with the
// source's intensity profiled out. Shared by the full maximum-likelihood estimate and the
// planner's running estimate.
#ifndef RADSEARCH_MODELS_ESTIMATE_POISSON_PROFILE_H_
#define RADSEARCH_MODELS_ESTIMATE_POISSON_PROFILE_H_

#include <vector>

#include "models/sim/geometry.h"

namespace radsearch {

// Measurements merged per node: the Poisson likelihood depends only on the total counts
// M and the total dwell T at each node.
struct NodeTotals {
  Cell node;
  double counts = 0.0;  // M
  double dwell = 0.0;   // T
};

// log L(mu) = sum_j M_j log(lambda_j) - T_j lambda_j with lambda_j = b + mu * g_j, for
// the gains g_j (InverseSquareGain of node j for the candidate position, aligned with
// `nodes`). Constants that do not depend on the source are dropped.
double PoissonLogLikelihood(const std::vector<NodeTotals>& nodes, const double* gains,
                            double background, double mu);

// The mu in [0, max_intensity] that maximises PoissonLogLikelihood (a concave 1-D problem,
// solved by safeguarded Newton). 0 when more intensity does not help.
double BestIntensity(const std::vector<NodeTotals>& nodes, const double* gains, double background,
                     double max_intensity);

// The same from a starting guess (for instance the previous measurement's answer), to a
// relative tolerance `rel_tol`: a warm start converges in two or three Newton steps.
double BestIntensityFrom(const std::vector<NodeTotals>& nodes, const double* gains,
                         double background, double max_intensity, double start, double rel_tol);

// -d^2 log L / d mu^2 at mu: the observed information about the intensity.
double IntensityInformation(const std::vector<NodeTotals>& nodes, const double* gains,
                            double background, double mu);

}  // namespace radsearch

#endif  // RADSEARCH_MODELS_ESTIMATE_POISSON_PROFILE_H_
