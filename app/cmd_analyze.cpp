// `talus analyze RUN [RUN ...]`: run-out analysis of a finished (or
// interrupted) run. Reads RUN/run.h5 — the resolved scene, the grains and
// every frame — takes the column's cross-section from the scene's column
// generator, and writes RUN/runout.json (all numbers),
// RUN/runout_directions.csv (one row per measured direction) and, through
// app/plots/plot_runout.py, the PNG plots. The deposit rule is
// app/analysis/runout.hpp's.
//
// Several RUNs are the pieces of one run, in order: each after the first
// resumed (`talus run --resume CHECKPOINT --out NEW`) from a checkpoint of
// the piece before it, as a run moved between machines is. Their frames are
// joined into one series and the results written in the last piece's
// directory. Pieces that do not join (another packing, a step the piece
// before never reached) are refused.
#include <kernels/constants.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "app/analysis/runout.hpp"
#include "app/version.hpp"
#include "app/commands.hpp"
#include "core/cross_section.hpp"
#include "io/h5_file.hpp"
#include "io/atomic_file.hpp"
#include "io/h5_writer.hpp"
#include "io/json.hpp"
#include "io/scene_parser.hpp"

namespace talus::app {
namespace {

namespace fs = std::filesystem;

// The sector rule beside the ray rule (app/analysis/runout.hpp), and the
// link factors R_inf is also measured with: how far the result owes to the rules.
constexpr double kSectorHalfWidth = 5.0 * kPi / 180.0;
constexpr double kSectorQuantile = 0.95;
constexpr double kOtherLinkFactors[] = {1.05, 1.5};

struct NamedDirection {
  double theta;
  std::string kind;  // "edge", "vertex", "long edge", "short edge", "any"
};

core::CrossSection cross_section_of(const io::ColumnGenerator& g) {
  core::CrossSection c = [&] {
    switch (g.cross_section) {
      case io::CrossSection::Square: return core::CrossSection::square(g.side);
      case io::CrossSection::Triangle: return core::CrossSection::triangle(g.side);
      case io::CrossSection::Rectangle: return core::CrossSection::rectangle(g.length, g.width);
      case io::CrossSection::Circle:
        return core::CrossSection::circle(g.radius, core::circle_segments(g.radius, g.cell_size));
      case io::CrossSection::Polygon: break;
    }
    std::vector<Eigen::Vector2d> v;
    for (const auto& p : g.vertices) v.emplace_back(p[0], p[1]);
    return core::CrossSection::polygon(v);
  }();
  return c;
}

std::vector<NamedDirection> measured_directions(const core::CrossSection& c) {
  std::vector<NamedDirection> out;
  if (c.kind() == core::CrossSection::Kind::Circle) {
    for (int k = 0; k < 8; ++k) out.push_back({k * kPi / 4, "any"});
    return out;
  }
  if (c.kind() == core::CrossSection::Kind::Rectangle) {
    for (double t : c.long_edge_directions()) out.push_back({t, "long edge"});
    for (double t : c.short_edge_directions()) out.push_back({t, "short edge"});
  } else {
    for (double t : c.edge_directions()) out.push_back({t, "edge"});
  }
  for (double t : c.vertex_directions()) out.push_back({t, "vertex"});
  for (auto& d : out) {  // [0, 2 pi), and -0 or 2 pi - eps printed as 0
    d.theta = std::fmod(d.theta, 2 * kPi);
    if (d.theta < 0) d.theta += 2 * kPi;
    if (d.theta > 2 * kPi - 1e-12 || d.theta < 1e-12) d.theta = 0.0;
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.theta < b.theta; });
  return out;
}

std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  std::ostringstream s;
  s << std::setprecision(10) << v;
  return s.str();
}

std::string json_array(const std::vector<double>& values) {
  std::string s = "[";
  for (std::size_t k = 0; k < values.size(); ++k) s += (k ? "," : "") + json_number(values[k]);
  return s + "]";
}

// One run.h5: the part of its frames the analysis reads.
struct RunPiece {
  fs::path path;
  std::string scene_text;
  bool complete = false;
  std::int64_t resumed_at_step = -1;  // -1: the piece starts at the release
  std::vector<std::int64_t> generator;
  std::vector<double> volume;
  std::vector<double> times;
  std::vector<std::int64_t> steps;
  std::vector<double> positions;  // [frame][grain][3]
};

RunPiece read_piece(const fs::path& h5_path) {
  RunPiece p;
  p.path = h5_path;
  io::h5::Handle file = io::h5::open_file(h5_path.string(), false);
  p.scene_text = io::h5::read_string_attribute(file.id(), "scene");
  p.complete = io::h5::read_int_attribute(file.id(), "complete") != 0;
  if (io::h5::has_attribute(file.id(), "resumed_at_step"))
    p.resumed_at_step = io::h5::read_int_attribute(file.id(), "resumed_at_step");
  p.generator = io::h5::read_dataset<std::int64_t>(file.id(), "grains/generator");
  p.volume = io::h5::read_dataset<double>(file.id(), "grains/volume");
  p.times = io::h5::read_dataset<double>(file.id(), "frames/time");
  p.steps = io::h5::read_dataset<std::int64_t>(file.id(), "frames/step");
  std::vector<hsize_t> dims;
  p.positions = io::h5::read_dataset<double>(file.id(), "frames/position", &dims);
  if (!p.complete && dims.size() == 3) {
    // An unfinished file may hold a frame's time without its positions.
    const std::size_t frames = std::min({p.times.size(), p.steps.size(), static_cast<std::size_t>(dims[0])});
    p.times.resize(frames);
    p.steps.resize(frames);
    dims[0] = frames;
    p.positions.resize(frames * dims[1] * dims[2]);
  }
  if (dims.size() != 3 || dims[0] != p.times.size() || dims[1] != p.generator.size() || dims[2] != 3 ||
      p.steps.size() != p.times.size())
    throw std::runtime_error("holds no frames of grain positions");
  return p;
}

// The joined series: frame f is row `row[f]` of piece `piece[f]`.
struct JoinedFrames {
  std::vector<double> times;
  std::vector<std::size_t> piece, row;
};

// A piece after the first must be the same packing and resolved scene and resume at a step the
// piece before it has a frame of (where that piece's checkpoint was
// written); the earlier piece's frames after that step were run again by the
// later piece and are left out.
JoinedFrames join_pieces(const std::vector<RunPiece>& pieces) {
  JoinedFrames j;
  for (std::size_t k = 0; k < pieces.size(); ++k) {
    const RunPiece& p = pieces[k];
    if (k > 0) {
      const RunPiece& before = pieces[k - 1];
      const std::string join = p.path.string() + " does not continue " + before.path.string() + ": ";
      if (p.generator != pieces.front().generator || p.volume != pieces.front().volume)
        throw std::runtime_error(join + "its grains are another packing");
      // A resume continues the resolved scene it was written for, physics included.
      const std::string difference = io::scene_difference(io::rewritten_recorded_scene(before.scene_text),
                                                          io::rewritten_recorded_scene(p.scene_text),
                                                          "the earlier piece", "it");
      if (!difference.empty()) throw std::runtime_error(join + "it runs another scene (" + difference + ")");
      if (p.resumed_at_step < 0)
        throw std::runtime_error(join + "it starts at the release (give the pieces of one run, in run order)");
      const auto at = std::find(before.steps.begin(), before.steps.end(), p.resumed_at_step);
      if (at == before.steps.end())
        throw std::runtime_error(join + "it resumes at step " + std::to_string(p.resumed_at_step) +
                                 ", where the earlier piece has no frame (its frames are steps " +
                                 std::to_string(before.steps.front()) + " to " + std::to_string(before.steps.back()) +
                                 "); a piece is missing between them, or they are out of order");
      // Drop the earlier piece's frames after the join.
      const std::size_t keep = static_cast<std::size_t>(at - before.steps.begin()) + 1;
      while (!j.piece.empty() && j.piece.back() == k - 1 && j.row.back() >= keep) {
        j.times.pop_back();
        j.piece.pop_back();
        j.row.pop_back();
      }
    }
    for (std::size_t r = 0; r < p.times.size(); ++r) {
      j.times.push_back(p.times[r]);
      j.piece.push_back(k);
      j.row.push_back(r);
    }
  }
  return j;
}

}  // namespace

CLI::App* add_analyze_command(CLI::App& app, AnalyzeArguments& args) {
  auto* cmd = app.add_subcommand(
      "analyze", "Run-out analysis of a run: R_inf per direction, Rn, Rt, alpha_eff, polar histograms, fronts "
                 "against time, deposit height map, plots");
  cmd->add_option("run", args.runs,
                  "Output directory of `talus run` (or its run.h5); several: the pieces of one run, each resumed "
                  "into a new directory from the piece before it, in run order (results go to the last)")
      ->required();
  cmd->add_option("--link-factor", args.link_factor,
                  "Grains closer than this times the sum of their radii belong to one cluster; the deposit is "
                  "the largest cluster")
      ->check(CLI::Range(1.0, 10.0))
      ->capture_default_str();
  cmd->add_option("--alpha-c-inf", args.alpha_c_inf,
                  "Transitional effective aspect ratio at infinite size, for the finite-size scaling axis");
  cmd->add_flag("--no-plots", args.no_plots, "Write the numbers only, no PNG plots");
  return cmd;
}

int analyze_command(const AnalyzeArguments& args) {
  std::vector<RunPiece> pieces;
  for (const std::string& run : args.runs) {
    const fs::path given(run);
    fs::path h5_path = fs::is_directory(given) ? given / "run.h5" : given;
    // A killed run leaves run.h5.part, readable up to its last frame.
    if (!fs::exists(h5_path) && fs::is_directory(given) && fs::exists(given / "run.h5.part")) {
      h5_path = given / "run.h5.part";
      std::cerr << "talus analyze: " << h5_path.string() << ": the run never finished (it was killed, or is still "
                << "running): analysing the frames it holds, as an incomplete run\n";
    }
    if (!fs::exists(h5_path)) {
      std::cerr << "talus analyze: " << h5_path.string() << " does not exist; give the output directory of "
                << "`talus run` or its run.h5\n";
      return kExitFailure;
    }
    try {
      pieces.push_back(read_piece(h5_path));
    } catch (const std::exception& e) {
      std::cerr << "talus analyze: " << h5_path.string() << ": " << e.what() << "\n";
      return kExitFailure;
    }
  }
  try {
    const JoinedFrames joined = join_pieces(pieces);
    const RunPiece& first = pieces.front();
    const fs::path h5_path = pieces.back().path;
    const fs::path out_dir = h5_path.parent_path().empty() ? fs::path(".") : h5_path.parent_path();
    const bool complete = pieces.back().complete;
    const io::Scene scene = io::parse_recorded_scene_text(first.scene_text, first.path.string() + " (resolved scene)");
    if (scene.generators.size() != 1 || scene.generators.front().type != io::GeneratorType::Column) {
      std::cerr << "talus analyze: " << first.path.string() << ": the run's scene has "
                << (scene.generators.size() == 1
                        ? std::string("a ") + io::to_string(scene.generators.front().type) + " generator"
                        : std::to_string(scene.generators.size()) + " generators")
                << "; the run-out analysis measures the collapse of one column (a generator of type \"column\")\n";
      return kExitFailure;
    }
    const io::ColumnGenerator& column = scene.generators.front();
    const core::CrossSection section = cross_section_of(column);
    const double axis_x = column.center[0], axis_y = column.center[1];

    // Friction of the base (the wall the column stands on: the first wall) and between grains.
    analysis::ScalingParameters scaling;
    scaling.mu_p = scene.materials.at(scene.material_index(column.material)).friction;
    if (scene.walls.empty()) {
      std::cerr << "talus analyze: the scene has no wall; alpha_eff needs the base friction mu_w\n";
      return kExitFailure;
    }
    scaling.mu_w = scene.materials.at(scene.material_index(scene.walls.front().material)).friction;
    if (args.alpha_c_inf) scaling.alpha_c_inf = *args.alpha_c_inf;

    const std::vector<double>& times = joined.times;
    const std::size_t n = first.generator.size();
    if (times.empty()) {
      std::cerr << "talus analyze: " << h5_path.string() << " holds no frames of grain positions\n";
      return kExitFailure;
    }
    if (first.resumed_at_step >= 0)
      std::cerr << "talus analyze: note: " << first.path.string() << " was resumed at step " << first.resumed_at_step
                << ", not at the release: the initial polar histogram and the fronts start at its first frame, t = "
                << times.front() << " s (give the earlier pieces first)\n";
    // Grains of the column only; each by its volume-equivalent radius (the
    // bounding radius of a Voronoi grain overstates its extent).
    std::vector<std::size_t> members;
    for (std::size_t i = 0; i < n; ++i)
      if (first.generator[i] == 0) members.push_back(i);
    auto frame_points = [&](std::size_t f) {
      std::vector<analysis::GrainPoint> pts;
      pts.reserve(members.size());
      const std::vector<double>& positions = pieces[joined.piece[f]].positions;
      const std::size_t row = joined.row[f];
      for (std::size_t i : members) {
        const double* p = &positions[(row * n + i) * 3];
        pts.push_back({p[0], p[1], p[2], std::cbrt(3.0 * first.volume[i] / (4.0 * kPi))});
      }
      return pts;
    };

    analysis::DepositRule rule;
    rule.link_factor = args.link_factor;
    const auto directions = measured_directions(section);

    // Fronts against time: the same rules on every frame; the polar
    // histogram of every frame.
    std::vector<std::vector<double>> fronts(directions.size()), sector_fronts(directions.size());
    std::vector<std::vector<double>> histograms;
    for (std::size_t f = 0; f < times.size(); ++f) {
      const auto pts = frame_points(f);
      const auto member = analysis::deposit_membership(pts, rule);
      for (std::size_t k = 0; k < directions.size(); ++k) {
        fronts[k].push_back(analysis::runout_along(pts, member, axis_x, axis_y, directions[k].theta));
        sector_fronts[k].push_back(analysis::runout_in_sector(pts, member, axis_x, axis_y, directions[k].theta,
                                                              kSectorHalfWidth, kSectorQuantile));
      }
      histograms.push_back(analysis::polar_histogram(pts, axis_x, axis_y));
    }
    const auto initial = frame_points(0);
    const auto final_pts = frame_points(times.size() - 1);
    const auto final_member = analysis::deposit_membership(final_pts, rule);
    const auto map = analysis::deposit_height_map(final_pts, final_member, column.cell_size);
    std::size_t excluded = 0;
    for (auto m : final_member) excluded += m ? 0 : 1;
    // How far R_inf moves with the deposit rule's link factor.
    std::vector<std::pair<double, std::vector<double>>> link_variants;
    for (const double factor : kOtherLinkFactors) {
      analysis::DepositRule other = rule;
      other.link_factor = factor;
      const auto member = analysis::deposit_membership(final_pts, other);
      std::vector<double> r;
      for (const auto& d : directions) r.push_back(analysis::runout_along(final_pts, member, axis_x, axis_y, d.theta));
      link_variants.emplace_back(factor, std::move(r));
    }

    std::vector<analysis::DirectionMeasures> measures;
    for (std::size_t k = 0; k < directions.size(); ++k) {
      const double R_i = section.radius_along(directions[k].theta);
      measures.push_back(analysis::measure_direction(directions[k].theta, R_i, fronts[k].back(), column.height,
                                                     section.equivalent_radius(), column.cell_size, scaling));
    }

    // runout.json, written under a temporary name and renamed.
    std::ostringstream json;
    json << "{\n \"run\": " << io::json_string(h5_path.string()) << ",\n \"pieces\": [";
    for (std::size_t k = 0; k < pieces.size(); ++k) json << (k ? ", " : "") << io::json_string(pieces[k].path.string());
    json << "],\n \"complete\": " << (complete ? "true" : "false")
         << ",\n \"final_time\": " << json_number(times.back())
         << ",\n \"cross_section\": {\"description\": " << io::json_string(section.describe())
         << ", \"area\": " << json_number(section.area()) << ", \"R_equiv\": " << json_number(section.equivalent_radius())
         << ", \"vertices\": [";
    for (std::size_t k = 0; k < section.vertices().size(); ++k)
      json << (k ? "," : "") << "[" << json_number(section.vertices()[k].x() + axis_x) << ","
           << json_number(section.vertices()[k].y() + axis_y) << "]";
    json << "]},\n \"height\": " << json_number(column.height) << ",\n \"grain_size\": " << json_number(column.cell_size)
         << ",\n \"mu_w\": " << json_number(scaling.mu_w) << ", \"mu_p\": " << json_number(scaling.mu_p)
         << ",\n \"rule\": {\"link_factor\": " << json_number(rule.link_factor)
         << ", \"runout\": \"farthest point of the ray in a deposit grain's plan-view disc\""
         << ", \"sector\": {\"half_width_deg\": " << json_number(kSectorHalfWidth * 180 / kPi)
         << ", \"quantile\": " << json_number(kSectorQuantile) << "}"
         << ", \"grain_radius\": \"volume-equivalent\"}"
         << ",\n \"grains\": " << members.size() << ", \"excluded_from_deposit\": " << excluded
         << ",\n \"directions\": [\n";
    for (std::size_t k = 0; k < measures.size(); ++k) {
      const auto& m = measures[k];
      json << "  {\"theta_deg\": " << json_number(m.theta * 180 / kPi) << ", \"kind\": " << io::json_string(directions[k].kind)
           << ", \"R_i\": " << json_number(m.R_i) << ", \"R_inf\": " << json_number(m.R_inf)
           << ", \"alpha\": " << json_number(m.alpha) << ", \"alpha_eff\": " << json_number(m.alpha_eff)
           << ", \"Rn\": " << json_number(m.Rn) << ", \"Rt\": " << json_number(m.Rt) << ", \"fss_y\": " << json_number(m.fss_y)
           << ", \"fss_x\": " << (m.fss_x ? json_number(*m.fss_x) : "null")
           << ", \"R_inf_sector\": " << json_number(sector_fronts[k].back()) << ", \"R_inf_link\": {";
      for (std::size_t v = 0; v < link_variants.size(); ++v)
        json << (v ? ", " : "") << "\"" << json_number(link_variants[v].first)
             << "\": " << json_number(link_variants[v].second[k]);
      json << "}}" << (k + 1 < measures.size() ? ",\n" : "\n");
    }
    json << " ],\n \"polar_histogram\": {\"initial\": " << json_array(analysis::polar_histogram(initial, axis_x, axis_y))
         << ",\n  \"final\": " << json_array(analysis::polar_histogram(final_pts, axis_x, axis_y))
         << ",\n  \"frames\": {\"time\": " << json_array(times) << ", \"histograms\": [";
    for (std::size_t f = 0; f < histograms.size(); ++f) json << (f ? ",\n   " : "") << json_array(histograms[f]);
    json << "]}},\n";
    json << " \"fronts\": {\"time\": " << json_array(times) << ", \"theta_deg\": [";
    for (std::size_t k = 0; k < directions.size(); ++k) json << (k ? "," : "") << json_number(directions[k].theta * 180 / kPi);
    json << "], \"front\": [";
    for (std::size_t k = 0; k < fronts.size(); ++k) json << (k ? "," : "") << json_array(fronts[k]);
    json << "], \"front_sector\": [";
    for (std::size_t k = 0; k < sector_fronts.size(); ++k) json << (k ? "," : "") << json_array(sector_fronts[k]);
    json << "]},\n \"height_map\": {\"x0\": " << json_number(map.x0) << ", \"y0\": " << json_number(map.y0)
         << ", \"cell\": " << json_number(map.cell) << ", \"nx\": " << map.nx << ", \"ny\": " << map.ny
         << ", \"top\": " << json_array(map.top) << "}\n}\n";
    io::write_text_atomically((out_dir / "runout.json").string(), json.str());

    std::ostringstream csv;
    csv << "theta_deg,kind,R_i_m,R_inf_m,alpha,alpha_eff,Rn,Rt,fss_y,fss_x\n";
    for (std::size_t k = 0; k < measures.size(); ++k) {
      const auto& m = measures[k];
      csv << json_number(m.theta * 180 / kPi) << "," << directions[k].kind << "," << json_number(m.R_i) << ","
          << json_number(m.R_inf) << "," << json_number(m.alpha) << "," << json_number(m.alpha_eff) << ","
          << json_number(m.Rn) << "," << json_number(m.Rt) << "," << json_number(m.fss_y) << ","
          << (m.fss_x ? json_number(*m.fss_x) : "") << "\n";
    }
    io::write_text_atomically((out_dir / "runout_directions.csv").string(), csv.str());

    // The table a person reads first.
    std::printf("run-out of %s (%s, t = %.4g s, %zu grains, %zu outside the deposit)\n", section.describe().c_str(),
                complete ? "complete" : "INCOMPLETE run", times.back(), members.size(), excluded);
    std::printf("  H = %.4g m, d = %.4g m, R_equiv = %.4g m, mu_w = %.3g, mu_p = %.3g\n", column.height,
                column.cell_size, section.equivalent_radius(), scaling.mu_w, scaling.mu_p);
    std::printf("  %8s %-10s %9s %9s %7s %9s %7s %7s\n", "theta", "direction", "R_i [m]", "R_inf [m]", "alpha",
                "alpha_eff", "Rn", "Rt");
    for (std::size_t k = 0; k < measures.size(); ++k) {
      const auto& m = measures[k];
      std::printf("  %7.1f° %-10s %9.4f %9.4f %7.3f %9.3f %7.3f %7.3f\n", m.theta * 180 / kPi,
                  directions[k].kind.c_str(), m.R_i, m.R_inf, m.alpha, m.alpha_eff, m.Rn, m.Rt);
    }
    std::printf("  written: %s, %s\n", (out_dir / "runout.json").string().c_str(),
                (out_dir / "runout_directions.csv").string().c_str());

    std::fflush(stdout);  // the table before the plot script's own lines
    if (!args.no_plots) {
      const fs::path script = fs::path(TALUS_SOURCE_DIR) / "app" / "plots" / "plot_runout.py";
      // Debian's python3 carries matplotlib (cmake/bootstrap.sh); TALUS_PYTHON overrides.
      const char* chosen = std::getenv("TALUS_PYTHON");
      const std::string python = chosen ? chosen : (fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3");
      const std::string command = python + " \"" + script.string() + "\" \"" + (out_dir / "runout.json").string() + "\"";
      if (std::system(command.c_str()) != 0)
        std::cerr << "talus analyze: the plots failed (" << command
                  << "); the numbers are written. Plots need python3 with numpy and matplotlib.\n";
    }
    return kExitOk;
  } catch (const std::exception& e) {
    std::cerr << "talus analyze: " << e.what() << "\n";
    return kExitFailure;
  }
}

}  // namespace talus::app
