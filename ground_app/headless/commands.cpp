#include "ground_app/headless/commands.hpp"

namespace terramesh::ground {

void AddAllCommands(CLI::App& app, CommandContext& ctx) {
  AddScanCommands(app, ctx);
  AddArchiveCommands(app, ctx);
  AddMissionCommands(app, ctx);
  AddRegisterCommands(app, ctx);
  AddEstimateCommands(app, ctx);
  AddImportCommands(app, ctx);
  AddEvaluateCommands(app, ctx);
  AddReproduceGuidanceCommands(app, ctx);
  AddMeshCommands(app, ctx);
  AddReproduceTerrainCommands(app, ctx);
  AddPlanCommands(app, ctx);
  AddReproducePlanningCommands(app, ctx);
  AddCertsCommands(app, ctx);
}

}  // namespace terramesh::ground
