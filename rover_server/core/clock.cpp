#include "rover_server/core/clock.hpp"

namespace terramesh::rover {

const WallClock& DefaultWallClock() {
  static const SystemWallClock clock;
  return clock;
}

}  // namespace terramesh::rover
