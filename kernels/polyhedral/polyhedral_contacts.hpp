#pragma once
// The sphero-polyhedral shape family (docs/polyhedral_step.md): the contact
// model PolyhedralContacts<Physics> that Step<PhysicsPolicy<...,
// PolyhedronFamily>> runs over the same state, binning, candidate pair
// list, gather and integration as spheres (kernels/step.hpp).
//
// A step's phases:
//   world frame    rotate every core vertex and face normal once;
//   motion         add this step's motion to P_i; relist where u_i > margin/2;
//   geometry       evaluate exactly each entry not proven apart;
//   pairs          hand-over, the contact law, and the sums into PairForce;
//   walls          inside the step's gather (wall_contacts.hpp).
// No floating-point atomics: a run is bitwise repeatable on one backend and
// thread count, and the two grain-pair parallelisms are the same run.
#include <kernels/contact_history.hpp>
#include <kernels/contact_law.hpp>
#include <kernels/energy.hpp>
#include <kernels/engine_state.hpp>
#include <kernels/materials.hpp>
#include <kernels/pair_list.hpp>
#include <kernels/rigid_wall.hpp>
#include <kernels/polyhedral/clearance.hpp>
#include <kernels/polyhedral/exact_evaluation.hpp>
#include <kernels/polyhedral/exact_list.hpp>
#include <kernels/polyhedral/feature_pair_list.hpp>
#include <kernels/polyhedral/history_io.hpp>
#include <kernels/polyhedral/listing.hpp>
#include <kernels/polyhedral/measure.hpp>
#include <kernels/polyhedral/motion_bound.hpp>
#include <kernels/polyhedral/pair_evaluation.hpp>
#include <kernels/polyhedral/setup.hpp>
#include <kernels/polyhedral/wall_contacts.hpp>
#include <kernels/polyhedral/world_frame.hpp>
#include <kernels/shape_table.hpp>
#include <kernels/state.hpp>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace talus {

template <class Physics>
class PolyhedralContacts {
 public:
  DeviceView<PairForce*> forces;              // one record per candidate grain pair
  DeviceView<ContactDissipation*> pair_lost;  // this step, per grain pair (TrackEnergy only)

  PolyhedralContacts(const GrainState& s, int pair_capacity, const std::vector<RigidWall>& walls,
                     const PolyhedralSetup& setup)
      : forces("pair_forces", pair_capacity), state_(s), shapes_(setup.shapes), margin_(setup.margin),
        skip_(setup.skip_by_clearance), parallelism_(setup.parallelism), pair_capacity_(pair_capacity),
        wall_count_(static_cast<int>(walls.size())) {
    if (!(setup.margin > 0)) throw std::invalid_argument("PolyhedralContacts: the feature listing margin must be > 0");
    if (!(setup.feature_pair_capacity > 0))
      throw std::invalid_argument("PolyhedralContacts: the feature pair capacity must be > 0");
    polyhedral::check_shape_ids(s, shapes_);
    const int capacity = setup.feature_pair_capacity;
    lists_[0] = FeaturePairList(pair_capacity, capacity, Physics::friction, setup.springs_per_pair);
    lists_[1] = FeaturePairList(pair_capacity, capacity, Physics::friction, setup.springs_per_pair);
    deferred_ = DeviceView<std::uint8_t*>("feature_pair_deferred", pair_capacity);
    touches_ = DeviceView<std::uint8_t*>("feature_pair_touches", capacity);
    geometry_ = DeviceView<PolyhedralContactGeometry*>("feature_pair_geometry", capacity);
    exact_.entry = DeviceView<int*>("feature_pair_exact", capacity);
    exact_.count = DeviceView<int>("feature_pair_exact_count");
    exact_.begin = DeviceView<int*>("feature_pair_exact_begin", pair_capacity);
    exact_.size = DeviceView<int*>("feature_pair_exact_size", pair_capacity);
    exact_.rest_clearance = DeviceView<Real*>("feature_pair_rest_clearance", pair_capacity);
    cache_ = polyhedral::make_world_frame_cache(s, shapes_);
    motion_.path = DeviceView<Real*>("feature_vertex_path", s.count);
    motion_.listing_position = DeviceView<Vec3*>("feature_listing_position", s.count);
    motion_.listing_orientation = DeviceView<Quat*>("feature_listing_orientation", s.count);
    motion_.last_position = DeviceView<Vec3*>("feature_last_position", s.count);
    motion_.last_orientation = DeviceView<Quat*>("feature_last_orientation", s.count);
    counts_ = DeviceView<int*>("feature_pair_count", pair_capacity + 1);
    if constexpr (Physics::track_energy) pair_lost = DeviceView<ContactDissipation*>("pair_lost", pair_capacity);
    if constexpr (Physics::walls) {
      walls_ = upload_walls(walls);
      if constexpr (Physics::friction) {
        wall_history_ = DeviceView<Vec3**>("wall_history", cache_.vertices.extent(0), wall_count_);
        wall_touching_ = DeviceView<int**>("wall_touching", s.count, wall_count_);
      }
    }
  }

  // The candidate pairs were rebuilt from `old_list` into `new_list`: relist.
  HistoryStatus on_rebuild(const PairList& old_list, const PairList& new_list) {
    if (new_list.pair_count > pair_capacity_) return {false, new_list.pair_count, pair_capacity_};
    polyhedral::refresh_world_frame(state_, shapes_, cache_);
    relist(old_list, new_list);
    return {true, new_list.pair_count, pair_capacity_};
  }

  void evaluate(const GrainState& s, const PairList& list, const MaterialTable& table, const Real history_dt,
                const Real prediction_dt) {
    polyhedral::refresh_world_frame(s, shapes_, cache_);
    if (polyhedral::track_vertex_motion(s, shapes_, motion_, image_, box_) > Real(0.5) * margin_) relist(list, list);
    const FeaturePairList& fp = lists_[current_];
    using Range = Kokkos::RangePolicy<ExecSpace, Kokkos::Schedule<Kokkos::Dynamic>>;
    if (parallelism_ == GrainPairParallelism::ThreadPerPair) {
      // Geometry, then pairs: a thread per grain pair, entries in list order;
      // the pairs walk only the entries the geometry pass put on the list.
      polyhedral::FeaturePairGeometryPerPair pass{shapes_,   s,         cache_, list.first, list.second,
                                                  list.shift, fp,       motion_.path, touches_, geometry_,
                                                  exact_,    skip_};
      int exact = 0;
      Kokkos::parallel_reduce("talus::polyhedral::geometry::per_pair", Range(0, list.pair_count), pass, exact);
      exact_evaluations_ += exact;
      evaluate_pairs({shapes_, s, list.first, list.second, list.shift, table.grain_grain, fp, touches_, geometry_,
                      forces, pair_lost, history_dt, prediction_dt, motion_.path, skip_, {fp, exact_}, deferred_},
                     list.pair_count);
      return;
    }
    // Geometry as scan (a team per grain pair lists the exact evaluations),
    // then one thread per listed entry; pairs walk only their block.
    Kokkos::deep_copy(exact_.count, 0);
    polyhedral::ExactEvaluationScan scan{list.first, list.second, fp, motion_.path, touches_, exact_, skip_};
    Kokkos::parallel_for("talus::polyhedral::geometry::scan",
                         Kokkos::TeamPolicy<ExecSpace>(list.pair_count, grain_pair_lanes()), scan);
    int exact = 0;
    Kokkos::deep_copy(exact, exact_.count);
    polyhedral::ExactFeaturePairGeometry geometry{shapes_, s,        cache_,    list.first, list.second, list.shift,
                                                  fp,      motion_.path, touches_, geometry_,  exact_.entry};
    Kokkos::parallel_for("talus::polyhedral::geometry::exact", Range(0, exact), geometry);
    exact_evaluations_ += exact;
    evaluate_pairs({shapes_, s, list.first, list.second, list.shift, table.grain_grain, fp, touches_, geometry_,
                    forces, pair_lost, history_dt, prediction_dt, motion_.path, skip_, {fp, exact_}, deferred_},
                   list.pair_count);
  }

  // The grains' periodic images (kernels/periodic_box.hpp), before the first
  // listing: the motion bound reads unwrapped positions.
  void set_periodic(const DeviceView<Vec3*>& image, const PeriodicBox& box) {
    image_ = image;
    box_ = box;
  }

  // The walls' poses and velocities for the next evaluation (moving walls).
  void set_walls(const std::vector<RigidWall>& walls) {
    if constexpr (Physics::walls) copy_walls(walls, walls_);
    (void)walls;
  }

  PolyhedralWallContacts<Physics> wall_contacts(const GrainState& s, const MaterialTable& table, const Vec3& gravity,
                                                const WallLoadRecorder& load) const {
    return {wall_count_, walls_, table.wall_grain, wall_history_, wall_touching_, shapes_, cache_, s, gravity, load,
            mesh_, mesh_history_};
  }

  // The mesh walls (step.hpp builds them and owns their history).
  void set_meshes(const MeshWalls& mesh, const MeshContactHistory& history) {
    mesh_ = mesh;
    mesh_history_ = history;
  }

  // Elastic energy, contact counts and the largest overlap. pair_contacts
  // counts touching grain pairs; wall_contacts touching (grain, wall) pairs.
  void measure(const GrainState& s, const PairList& list, const MaterialTable& table, EnergyReport& r) const {
    polyhedral::refresh_world_frame(s, shapes_, cache_);  // the views are shared handles: const only in name
    const polyhedral::PairMeasure pm =
        polyhedral::measure_feature_pairs<Physics::friction>(s, shapes_, cache_, list, lists_[current_], table);
    r.elastic += pm.elastic;
    r.pair_contacts += pm.touching_pairs;
    if (pm.max_overlap > r.max_overlap) r.max_overlap = pm.max_overlap;
    if constexpr (Physics::walls)
      polyhedral::measure_walls<Physics::friction>(s, shapes_, cache_, walls_, wall_history_, table, r);
  }

  // Room for pair_capacity candidate grain pairs in every per-pair buffer,
  // the current listing kept (kernels/step.hpp grows the pair lists).
  void grow_pairs(int pair_capacity) {
    Kokkos::resize(forces, pair_capacity);
    if constexpr (Physics::track_energy) Kokkos::resize(pair_lost, pair_capacity);
    Kokkos::resize(counts_, pair_capacity + 1);
    Kokkos::resize(exact_.begin, pair_capacity);
    Kokkos::resize(exact_.size, pair_capacity);
    Kokkos::resize(exact_.rest_clearance, pair_capacity);
    Kokkos::resize(deferred_, pair_capacity);
    lists_[0].reserve_pairs(pair_capacity);
    lists_[1].reserve_pairs(pair_capacity);
    pair_capacity_ = pair_capacity;
  }

  // Diagnostics of the current listing.
  ContactWork work() const {
    return {relists_, exact_evaluations_, lists_[current_].count,
            static_cast<long>(lists_[0].capacity) + lists_[1].capacity, growths_, lists_[current_].springs.records,
            spring_growths_};
  }
  const FeaturePairList& feature_pairs() const { return lists_[current_]; }

  // Checkpoints (history_io.hpp).
  void export_history(const PairList& list, EngineState& out) const {
    if constexpr (Physics::friction) {
      polyhedral::export_feature_history(list, lists_[current_], out);
      if constexpr (Physics::walls) polyhedral::export_wall_history(wall_history_, wall_touching_, out);
    }
    (void)list;
    (void)out;
  }

  void import_history(const PairList& list, const EngineState& in) {
    if constexpr (Physics::friction) {
      polyhedral::import_feature_history(list, lists_[current_], in);
      if constexpr (Physics::walls) polyhedral::import_wall_history(wall_history_, wall_touching_, in);
    }
    (void)list;
    (void)in;
  }

 private:
  // Lists the feature pairs of new_pairs at the current poses into the other
  // buffer, carrying history from (old_pairs, current buffer). old_pairs may
  // be new_pairs (a relisting for rotation without a candidate pair rebuild).
  void relist(const PairList& old_pairs, const PairList& new_pairs) {
    FeaturePairList& fresh = lists_[1 - current_];
    const int np = new_pairs.pair_count;
    polyhedral::count_feature_pairs_per_pair(state_, shapes_, cache_, new_pairs, margin_, counts_, parallelism_);
    const int total = detail::exclusive_scan(counts_, fresh.offset, np);
    if (total > fresh.capacity) grow_entries(fresh, total);
    polyhedral::fill_feature_pairs_per_pair(state_, shapes_, cache_, new_pairs, margin_, fresh, parallelism_);
    fresh.count = total;
    if constexpr (Physics::friction) {
      // The fresh list's blocks hold what the current one's do.
      const FeaturePairHistory& held = lists_[current_].springs;
      if (fresh.springs.records < held.records)
        fresh.springs.reserve(static_cast<int>(fresh.springs.id.extent(0)), held.records);
      polyhedral::carry_feature_history(old_pairs, lists_[current_], new_pairs, fresh);
    }
    polyhedral::set_pair_clearance(new_pairs, fresh, Physics::friction);
    polyhedral::reset_motion_reference(state_, motion_, image_, box_);  // the poses are the new reference
    current_ = 1 - current_;
    ++relists_;
  }

  // A listing needs more entries than `list` holds: room for a quarter more
  // (so that growth is rare), and the per-entry scratch of a step to match.
  // Capacities never change a run's arithmetic: the bits are those of a run
  // that had the room from the start.
  void grow_entries(FeaturePairList& list, const int needed) {
    const long wanted = static_cast<long>(needed) + needed / 4;
    const int capacity = static_cast<int>(std::min<long>(wanted, std::numeric_limits<int>::max()));
    const long entry_bytes = sizeof(FeaturePairId) + sizeof(int) + sizeof(Real) + (Physics::friction ? 1 : 0) + 1 +
                             sizeof(PolyhedralContactGeometry) + sizeof(int);
    try {
      list.reserve_entries(capacity);
      if (static_cast<long>(touches_.extent(0)) < capacity) {
        Kokkos::realloc(touches_, capacity);
        Kokkos::realloc(geometry_, capacity);
        Kokkos::realloc(exact_.entry, capacity);
      }
    } catch (const std::exception& e) {
      throw std::runtime_error("feature pair buffer: the listing needs " + std::to_string(needed) +
                               " feature pairs and room for " + std::to_string(capacity) + " (about " +
                               std::to_string(static_cast<long>(capacity) * entry_bytes / (1 << 20)) +
                               " MiB) could not be allocated (" + e.what() +
                               "); the run is larger than this device's memory: run fewer grains or on a "
                               "device with more memory");
    }
    ++growths_;
  }

  // The pair evaluation; grain pairs that need more spring records than a
  // block holds are deferred, the blocks of both lists grown to a quarter
  // more than the most needed, and the deferred pairs evaluated alone.
  void evaluate_pairs(const polyhedral::PairEvaluation<Physics, polyhedral::ExactEntries>& eval, const int pairs) {
    using Range = Kokkos::RangePolicy<ExecSpace, Kokkos::Schedule<Kokkos::Dynamic>>;
    int needed = 0;
    Kokkos::parallel_reduce("talus::polyhedral::pairs::evaluate", Range(0, pairs), eval, Kokkos::Max<int>(needed));
    if constexpr (Physics::friction) {
      if (needed <= eval.fp.springs.records) return;
      for (FeaturePairList& l : lists_)
        l.springs.reserve(static_cast<int>(l.springs.id.extent(0)), FeaturePairHistory::grown(needed));
      ++spring_growths_;
      auto retry = eval;
      retry.fp.springs = lists_[current_].springs;
      retry.deferred_only = true;
      int again = 0;
      Kokkos::parallel_reduce("talus::polyhedral::pairs::evaluate_deferred", Range(0, pairs), retry,
                              Kokkos::Max<int>(again));
    }
  }

  GrainState state_;  // the step's state views (shared handles)
  ShapeTable shapes_;
  Real margin_ = 0;
  bool skip_ = true;
  GrainPairParallelism parallelism_ = GrainPairParallelism::ThreadPerPair;
  int pair_capacity_ = 0;
  int wall_count_ = 0;
  int current_ = 0;
  long relists_ = 0;
  long exact_evaluations_ = 0;
  long growths_ = 0;
  long spring_growths_ = 0;
  FeaturePairList lists_[2];
  DeviceView<std::uint8_t*> deferred_;  // per grain pair: left by the evaluation for want of spring records
  // This step's overlap > 0 of every listed feature pair, and the geometry
  // of those that touch (kept apart: most entries are skipped, and the
  // per-pair loops then read one byte per entry, not the whole geometry).
  DeviceView<std::uint8_t*> touches_;
  DeviceView<PolyhedralContactGeometry*> geometry_;
  polyhedral::ExactEvaluations exact_;  // this step's exact evaluations (the geometry pass's list)
  WorldFrameCache cache_;               // this step's world-frame vertices and normals
  polyhedral::MotionReference motion_;  // u_i and P_i since the listing
  DeviceView<Vec3*> image_;             // periodic images (no rows: none)
  PeriodicBox box_;
  DeviceView<int*> counts_;
  DeviceView<RigidWall*> walls_;
  DeviceView<Vec3**> wall_history_;
  DeviceView<int**> wall_touching_;
  MeshWalls mesh_;
  MeshContactHistory mesh_history_;
};

struct PolyhedronFamily {
  template <class Physics>
  using Contacts = PolyhedralContacts<Physics>;
  using Setup = PolyhedralSetup;
  static constexpr const char* name = "polyhedra";
};

}  // namespace talus
