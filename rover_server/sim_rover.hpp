// The rover on the built-in simulated world (docs/api.md, "rover_server"): the world from the
// config's seed (or a DEM raster, --world), the rover body driving on it (common/sim RoverModel
// on WorldGround) with the simulated IMU, wheels and compass — or serial devices for the IMU and
// the compass when the config names them — the ray-cast LIDAR on its mast (or a replay of
// recorded scans, --scans, or of an archived mission, --replay, which also sets the start pose),
// the a-priori map (a coarse, noisy DEM of the world) and the rover core over all of it.
#pragma once

#include <memory>

#include "common/core/error.hpp"
#include "common/terrain/dem_mesh.hpp"
#include "rover_server/config.hpp"
#include "rover_server/core/rover.hpp"

namespace terramesh::sim {
struct World;
struct WorldConfig;
struct LidarConfig;
class WorldGround;
}  // namespace terramesh::sim

namespace terramesh::rover {

struct SimulatedRover {
  std::unique_ptr<sim::World> world;         // outlives everything below
  std::unique_ptr<sim::WorldGround> ground;  // the body drives on it
  std::unique_ptr<Rover> rover;
  ~SimulatedRover();
};

// The common/sim configurations a RoverServerConfig stands for (the ground app's offline
// `scan simulate` builds the same world and LIDAR from the same numbers).
sim::WorldConfig WorldConfigOf(const RoverServerConfig& config);
sim::LidarConfig LidarConfigOf(const RoverServerConfig& config);
// The rover's own settings (control loop, lease, approvals) from the server config.
RoverConfig RoverConfigOf(const RoverServerConfig& config);

// The a-priori terrain of a world: its ground height sampled at cell centres every cell_m, plus
// Gaussian noise of noise_sigma_m (seeded), as a DEM raster (rows north to south).
terrain::DemRaster PriorDemOf(const sim::World& world, double cell_m, double noise_sigma_m,
                              uint64_t seed);

// Generates the world and places the rover. Errors name the bad field (a start pose off the
// world, an invalid world or LIDAR parameter, a serial device that cannot be opened, a scan
// folder that does not exist, an archive or mission to replay that cannot be, ArchiveScans::Open).
Result<std::unique_ptr<SimulatedRover>> BuildSimulatedRover(const RoverServerConfig& config);

}  // namespace terramesh::rover
