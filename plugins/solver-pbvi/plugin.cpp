// The descriptor of the "pbvi" solver plugin.
#include "pbvi.hpp"
#include "semap/plugin/descriptor.hpp"

SEMAP_EXPORT_PLUGIN(semap::solvers::PbviSolver, "pbvi", "solver", "1.0",
                    "PBVI (Pineau, Gordon & Thrun 2003): point-based value iteration with belief expansion, factored IR backups");
