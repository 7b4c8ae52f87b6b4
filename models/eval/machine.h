// A one-line description of the machine a figure was measured on.
#ifndef RADSEARCH_MODELS_EVAL_MACHINE_H_
#define RADSEARCH_MODELS_EVAL_MACHINE_H_

#include <string>

namespace radsearch {

// "<CPU model>, <n> cores, <OS> <arch>", from /proc/cpuinfo and uname.
std::string MachineDescription();

}  // namespace radsearch

#endif  // RADSEARCH_MODELS_EVAL_MACHINE_H_
