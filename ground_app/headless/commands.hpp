// The headless subcommands. Each group lives in its own file (cmd_<group>.cpp) exposing
// Add<Group>Commands and is registered by one line in commands.cpp.
#pragma once

#include <CLI/CLI.hpp>

#include "ground_app/headless/command_context.hpp"

namespace terramesh::ground {

void AddScanCommands(CLI::App& app, CommandContext& ctx);     // cmd_scan.cpp
void AddArchiveCommands(CLI::App& app, CommandContext& ctx);  // cmd_archive.cpp
void AddMissionCommands(CLI::App& app, CommandContext& ctx);  // cmd_mission.cpp

void AddRegisterCommands(CLI::App& app, CommandContext& ctx);  // cmd_register.cpp

// cmd_estimate.cpp; cmd_reproduce_guidance.cpp (finds or creates the shared `reproduce` group).
void AddEstimateCommands(CLI::App& app, CommandContext& ctx);
void AddReproduceGuidanceCommands(CLI::App& app, CommandContext& ctx);

void AddMeshCommands(CLI::App& app, CommandContext& ctx);              // cmd_mesh.cpp
void AddReproduceTerrainCommands(CLI::App& app, CommandContext& ctx);  // cmd_reproduce_terrain.cpp

// cmd_plan.cpp; cmd_reproduce_planning.cpp
void AddPlanCommands(CLI::App& app, CommandContext& ctx);
void AddReproducePlanningCommands(CLI::App& app, CommandContext& ctx);

void AddCertsCommands(CLI::App& app, CommandContext& ctx);  // cmd_certs.cpp
// cmd_import.cpp (import bag), cmd_evaluate.cpp (evaluate)
void AddImportCommands(CLI::App& app, CommandContext& ctx);
void AddEvaluateCommands(CLI::App& app, CommandContext& ctx);

// Registers every group.
void AddAllCommands(CLI::App& app, CommandContext& ctx);

}  // namespace terramesh::ground
