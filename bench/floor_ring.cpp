#include "floor_ring.hpp"

#include <stdexcept>
#include <string>

namespace dsr::bench {

FloorRing::FloorRing(int depth, int min_delay) : depth_(depth), min_delay_(min_delay) {
  if (min_delay < 0) throw std::invalid_argument("FloorRing: negative delay " + std::to_string(min_delay));
  if (depth < min_delay + 2)
    throw std::invalid_argument("FloorRing: depth " + std::to_string(depth) + " below the delay + 2 (" +
                                std::to_string(min_delay + 2) + ") can deadlock");
}

}  // namespace dsr::bench
