// talus inspect SCENE.toml [--json] [--listing]: builds the scene without running it.
// talus scene-reference: prints io/scene_reference.md.
#include <Kokkos_Core.hpp>

#include <iostream>

#include "app/commands.hpp"
#include "io/engine_setup.hpp"
#include "io/first_listing.hpp"
#include "io/json.hpp"
#include "io/scene_parser.hpp"
#include "io/scene_summary.hpp"
#include "kernels/backend_info.hpp"
#include "kernels/config.hpp"

namespace talus::app {

CLI::App* add_inspect_command(CLI::App& app, InspectArguments& args) {
  auto* cmd = app.add_subcommand("inspect", "Build a scene without running it: grains, solid fraction, mass, bounds, "
                                            "shapes, the time step and why, memory");
  cmd->add_option("scene", args.scene, "Scene file (TOML)")->required();
  cmd->add_option("--set", args.overrides, "Override a scene key: path.key=value (repeatable)");
  cmd->add_flag("--json", args.json, "Print JSON instead of text");
  cmd->add_flag("--listing", args.listing,
                "Also build the step and list the packing once: candidate pairs, feature pairs and their buffer, "
                "and the memory with it (takes as long as a run's set-up)");
  return cmd;
}

int inspect_command(const InspectArguments& args) {
  try {
    io::Scene scene = io::parse_scene_file(args.scene, args.overrides);
    const io::BuiltScene built = io::prepare_scene(scene);
    io::SceneSummary summary = io::summarize(scene, built);
    if (args.listing) summary.first_listing = io::measure_first_listing(scene, built);
    const std::string cost =
        predict_summary_cost(summary, summary.steps, scene.simulation.end == io::EndCondition::Rest);
    if (args.json) {
      std::cout << io::format_summary_json(summary);
    } else {
      std::cout << io::format_summary(summary, default_execution_space(), ExecSpace().concurrency()) << cost
                << study_summary(scene);
    }
    return kExitOk;
  } catch (const io::SceneError& error) {
    if (args.json) std::cout << io::json_error("the scene is not valid", error.messages());
    std::cerr << "talus inspect: the scene is not valid:\n" << error.what() << "\n";
    return kExitBadScene;
  }
}

CLI::App* add_scene_reference_command(CLI::App& app) {
  return app.add_subcommand("scene-reference", "Print the scene file reference (every key, unit, default, range)");
}

int scene_reference_command() {
  std::cout << io::scene_reference_markdown();
  return kExitOk;
}

}  // namespace talus::app
