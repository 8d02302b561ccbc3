// The exact backend as a plugin.
#include "exact_backend.hpp"
#include "semap/plugin/descriptor.hpp"

SEMAP_EXPORT_PLUGIN(semap::inference::ExactBackend, "exact", "inference", "1.0",
                    "Exact marginals: ground program compiled to an OBDD or a d-DNNF, weighted model counting, kept "
                    "for new probabilities");
