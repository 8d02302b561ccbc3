#include "semap/core/error.hpp"

namespace semap {

// Key functions: the vtables and type_info of the error types are emitted
// here, in libsemap, and nowhere else.
Error::~Error() = default;
InputError::~InputError() = default;
PluginError::~PluginError() = default;
ModelError::~ModelError() = default;
PrecisionError::~PrecisionError() = default;
ImpossibleEvidence::~ImpossibleEvidence() = default;
Interrupted::~Interrupted() = default;

}  // namespace semap
