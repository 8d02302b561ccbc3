#pragma once
/// @file Output folders: created with a message that names them, never an
/// escaping std::filesystem_error.

#include <string>
#include <vector>

namespace semap {

/// Creates the folder `path` and its parents if missing. Throws InputError
/// naming `path` and the reason when it cannot (a file in the way, a
/// read-only or virtual file system).
void createOutputFolder(const std::string& path);

/// Throws InputError when writing `output` would replace one of `inputs`
/// (the same file by another name included: links, ./a vs a), e.g.
/// `semap solve m.pomdp -o m.pomdp`. An `output` that does not exist yet
/// is fine; an empty one is an error ("no file name").
void refuseOverwritingInput(const std::string& output, const std::vector<std::string>& inputs,
                            const std::string& option);

}  // namespace semap
