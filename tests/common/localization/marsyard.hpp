// The ERC MarsYard heightmap (shared/data/terrain/erc_marsyard, SOURCE.md: a 50 m x 50 m terrain
// model at 0.195 m, made by a third party) as a common/sim world, and views for a map of it.
#pragma once

#include <algorithm>
#include <filesystem>
#include <vector>

#include <Eigen/Core>

#include "common/core/error.hpp"
#include "common/io/dem_io.hpp"
#include "common/sim/world.hpp"

namespace terramesh::test {

inline constexpr const char* kMarsYardDem = "terrain/erc_marsyard/marsyard2022_terrain_hm.tif";

// NoData cells (none inside the yard) take the lowest height.
inline Result<sim::World> MarsYardWorld(const std::filesystem::path& data_dir) {
  auto dem = io::ReadDem(data_dir / kMarsYardDem);
  if (!dem.ok()) return dem.error();
  double lowest = 1e300;
  for (size_t i = 0; i < dem->heights_m.size(); ++i) {
    if (dem->nodata_mask[i] == 0) lowest = std::min(lowest, dem->heights_m[i]);
  }
  std::vector<float> h(dem->heights_m.size());
  for (size_t i = 0; i < h.size(); ++i) {
    h[i] = static_cast<float>(dem->nodata_mask[i] == 0 ? dem->heights_m[i] : lowest);
  }
  return sim::WorldFromHeightmap(h, dem->rows, dem->cols, dem->cell_size_x_m);
}

// Five map views (x, y, yaw) spread over the yard, each looking across its middle.
inline std::vector<Eigen::Vector3d> MarsYardMapViews() {
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  return {{10.0, 10.0, 45.0 * kDeg},
          {40.0, 10.0, 135.0 * kDeg},
          {40.0, 40.0, -135.0 * kDeg},
          {10.0, 40.0, -45.0 * kDeg},
          {25.0, 8.0, 90.0 * kDeg}};
}

}  // namespace terramesh::test
