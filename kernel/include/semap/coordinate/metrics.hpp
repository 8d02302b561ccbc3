#pragma once
/// @file The quality of the global belief: the Hellinger distance of Eq. 14.

#include <string>
#include <vector>

#include "semap/pomdp/model.hpp"

namespace semap::coordinate {

/// Eq. 14: H(U,V) = (1/sqrt 2) sqrt(sum_i (sqrt u_i - sqrt v_i)^2); throws Error on different sizes.
double hellingerDistance(const std::vector<double>& u, const std::vector<double>& v);
/// H between `p` and the one-hot distribution at index `truth` (the perfect
/// belief); truth < 0 (outside p's support) gives 1.
double hellingerToTruth(const std::vector<double>& p, int truth);
/// A short stable fingerprint (16 hex digits, FNV-1a) of a model's sizes,
/// names, matrices, rewards, discount and IR factors: part of a policy's identity.
std::string modelFingerprint(const pomdp::Model& model);
/// FNV-1a of a text, 16 hex digits.
std::string fingerprint(const std::string& text);

}  // namespace semap::coordinate
