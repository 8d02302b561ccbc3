#include "semap/core/seeder.hpp"

namespace semap {

uint64_t splitmix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

uint64_t Seeder::seedFor(const std::string& name, uint64_t index) const {
  // FNV-1a of the name: stable across platforms and standard libraries,
  // unlike std::hash.
  uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : name) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return splitmix64(splitmix64(root_ ^ h) + index);
}

}  // namespace semap
