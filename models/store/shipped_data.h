// Where the data shipped with radsearch lies: the model store (models/pretrained) and the
// area layouts (models/layouts).
#ifndef RADSEARCH_MODELS_STORE_SHIPPED_DATA_H_
#define RADSEARCH_MODELS_STORE_SHIPPED_DATA_H_

#include <string>

namespace radsearch {

// `<prefix>/share/radsearch/<name>` for a binary installed as `<prefix>/bin/<binary>` by
// `cmake --install` (found from `executable`, or from /proc/self/exe when it is empty), where
// that folder exists; otherwise `source_dir`, the source tree's folder the build was made from.
// So a build tree's binaries read the source tree, and an installed (or packaged, or
// containerised) one reads its own copy.
std::string ShippedDataDir(const std::string& name, const std::string& source_dir,
                           const std::string& executable = "");

}  // namespace radsearch

#endif  // RADSEARCH_MODELS_STORE_SHIPPED_DATA_H_
