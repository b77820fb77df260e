// The "cost" line of talus inspect and talus run (io/cost_model.hpp).
#include <Kokkos_Core.hpp>

#include "app/commands.hpp"
#include "app/version.hpp"
#include "io/cost_model.hpp"
#include "kernels/backend_info.hpp"
#include "kernels/config.hpp"

namespace talus::app {

std::string predicted_cost_line(std::int64_t grains, bool polyhedra, std::int64_t steps, bool at_most) {
  const std::string path = io::cost_model_path(TALUS_SOURCE_DIR);
  const std::string family = polyhedra ? "polyhedra" : "spheres";
  try {
    const std::vector<io::CostMeasurement> model = io::read_cost_model(path);
    const io::CostPrediction p = io::predict_cost(model, device_name(), default_execution_space(),
                                                  ExecSpace().concurrency(), family, grains, steps);
    return "cost       " +
           io::format_cost(p, steps, at_most, device_name(), default_execution_space(), family, path) + "\n";
  } catch (const std::exception& error) {
    return std::string("cost       unknown: ") + error.what() + "\n";
  }
}

}  // namespace talus::app
