// Early return on error, for functions that return absl::Status or absl::StatusOr<T>.
#ifndef RADSEARCH_COMMON_STATUS_MACROS_H_
#define RADSEARCH_COMMON_STATUS_MACROS_H_

#include <utility>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

// Returns the status of `expr` (an absl::Status) from the enclosing function when it is not OK.
#define RADSEARCH_RETURN_IF_ERROR(expr)                    \
  do {                                                     \
    absl::Status radsearch_status_ = (expr);               \
    if (!radsearch_status_.ok()) return radsearch_status_; \
  } while (0)

#define RADSEARCH_STATUS_CONCAT_INNER_(a, b) a##b
#define RADSEARCH_STATUS_CONCAT_(a, b) RADSEARCH_STATUS_CONCAT_INNER_(a, b)

// `lhs = *expr` for an absl::StatusOr<T> `expr` that is OK; else returns its status from the
// enclosing function. `lhs` may declare a variable (`auto x`, `const Area area`) or name one.
// Evaluates `expr` once. Not usable as the body of an unbraced if or loop.
#define RADSEARCH_ASSIGN_OR_RETURN(lhs, expr)                                                    \
  RADSEARCH_ASSIGN_OR_RETURN_IMPL_(RADSEARCH_STATUS_CONCAT_(radsearch_statusor_, __LINE__), lhs, \
                                   expr)
#define RADSEARCH_ASSIGN_OR_RETURN_IMPL_(statusor, lhs, expr) \
  auto statusor = (expr);                                     \
  if (!statusor.ok()) return std::move(statusor).status();    \
  lhs = *std::move(statusor)

#endif  // RADSEARCH_COMMON_STATUS_MACROS_H_
