// The descriptor of the "perseus" solver plugin.
#include "perseus.hpp"
#include "semap/plugin/descriptor.hpp"

SEMAP_EXPORT_PLUGIN(semap::solvers::PerseusSolver, "perseus", "solver", "1.0",
                    "Perseus (Spaan & Vlassis 2005): randomized point-based value iteration with factored IR backups");
