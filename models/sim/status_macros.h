// Early return on error, for functions that return absl::Status or absl::StatusOr<T>.
#ifndef RADSEARCH_MODELS_SIM_STATUS_MACROS_H_
#define RADSEARCH_MODELS_SIM_STATUS_MACROS_H_

#include "absl/status/status.h"

// Returns the status of `expr` from the enclosing function when it is not OK.
#define RADSEARCH_RETURN_IF_ERROR(expr)                    \
  do {                                                     \
    absl::Status radsearch_status_ = (expr);               \
    if (!radsearch_status_.ok()) return radsearch_status_; \
  } while (0)

#endif  // RADSEARCH_MODELS_SIM_STATUS_MACROS_H_
