#pragma once
// The DEM time step as a template on a physics policy. What a scene does not
// use is compiled out: without friction there is no history buffer and no
// tangential code, without damping no dashpot term, without walls no wall
// loop or wall history, without energy tracking no dissipation records. The
// shape family (spheres or sphero-polyhedra) supplies the narrow phase and
// contact model over the same state, binning, pair list, gather and
// integration.
//
// One step (velocity Verlet, kick-drift-kick):
//   1. kick + drift of every grain, max displacement since the last list build;
//   2. rebuild bins, pairs and carried history if a grain moved > skin / 2;
//   3. each candidate pair writes its force record into its own slot;
//   4. each grain gathers its records (as first grain, then as second, in
//      pair order) and its wall contacts, then takes the second half kick.
// No floating-point atomics anywhere: the same scene on the same backend and
// thread count gives bitwise identical trajectories.
#include <kernels/binning.hpp>
#include <kernels/energy.hpp>
#include <kernels/engine_state.hpp>
#include <kernels/integrate.hpp>
#include <kernels/pair_list.hpp>
#include <kernels/periodic_box.hpp>
#include <kernels/contact_history.hpp>
#include <kernels/contact_law.hpp>
#include <kernels/mesh_wall.hpp>
#include <kernels/mesh_wall_contacts.hpp>
#include <kernels/rigid_wall.hpp>
#include <kernels/wall_load.hpp>
#include <kernels/wall_motion.hpp>
#include <kernels/state.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace talus {

// A shape family (SphereFamily in sphere_contact.hpp, PolyhedronFamily in
// polyhedral/polyhedral_contacts.hpp) names its contact model, the setup
// that model takes beyond the step's arguments, and its name.
template <bool Friction, bool Damping, bool Walls, bool TrackEnergy, class ShapeFamily>
struct PhysicsPolicy {
  static constexpr bool friction = Friction;
  static constexpr bool damping = Damping;
  static constexpr bool walls = Walls;
  static constexpr bool track_energy = TrackEnergy;
  using Family = ShapeFamily;

  static std::string name() {
    return std::string(ShapeFamily::name) + (Friction ? "+friction" : "") + (Damping ? "+damping" : "") +
           (Walls ? "+walls" : "") + (TrackEnergy ? "+energy" : "");
  }
};

struct StepSettings {
  Real dt = 0;
  Real skin = 0;  // pair list margin, m
  Vec3 gravity{0, 0, 0};
  Vec3 domain_lo{0, 0, 0};  // every grain centre must stay inside [lo, hi]
  Vec3 domain_hi{0, 0, 0};
  // Axes along which the domain is periodic (periodic_box.hpp); its lo and
  // length are the domain's.
  bool periodic[3] = {false, false, false};
  int pair_capacity = 0;  // candidate pairs (and history slots) the buffers hold
  // Per wall, in the walls' order (or empty: none moves): its prescribed
  // motion from the walls' poses at t = 0.
  std::vector<WallMotion> wall_motions;
  // Record the load on each wall (kernels/wall_load.hpp) at the last step of
  // every advance(), for wall_loads().
  bool record_wall_loads = false;
  // The mesh walls' triangles (kernels/mesh_wall.hpp), each naming its row
  // among the walls (a WallShape::Mesh wall, which carries its material and
  // load row).
  std::vector<MeshWallInput> meshes;
};

// Host-side interface: the time loop holds one instantiation through it.
class StepEngine {
 public:
  virtual ~StepEngine() = default;
  virtual void advance(long steps) = 0;
  virtual EnergyReport energy() const = 0;
  virtual const GrainState& state() const = 0;
  virtual long rebuild_count() const = 0;
  virtual ContactWork contact_work() const = 0;
  virtual int pair_count() const = 0;
  // Candidate pair slots the lists hold now, and how often they grew (a
  // rebuild that needed more than the scene's pairs_per_grain gave).
  virtual int pair_capacity() const = 0;
  virtual long pair_growths() const = 0;
  virtual std::string physics_name() const = 0;

  // Checkpoints (kernels/engine_state.hpp). rebuild_now() rebuilds the
  // candidate pairs and the contacts' lists at the current poses, as a grain
  // moving beyond skin / 2 would; export_state() then holds everything the
  // next step reads: grain state (angular velocity in the body frame, the
  // last force and torque for the first half kick and the dashpot's
  // prediction), dissipation totals, and the contact history by key.
  // import_state() puts it into a step built for the same scene, rebuilds
  // the lists from the imported poses and takes the history back by key:
  // the next steps are those of the step that exported, bit for bit.
  virtual void rebuild_now() = 0;
  virtual EngineState export_state() const = 0;
  virtual void import_state(const EngineState& state) = 0;
  // Host copy of the touching grain pairs and their forces (read before any
  // rebuild_now(): the records belong to the list they were evaluated on).
  virtual std::vector<PairForceRecord> touching_pair_forces() const = 0;
  // The walls now (moved where they move), the walls at any time t of the
  // schedule, and the load on each at the last step (empty unless
  // StepSettings::record_wall_loads).
  virtual std::vector<RigidWall> walls() const = 0;
  virtual std::vector<RigidWall> walls_at_time(Real t) const = 0;
  virtual std::vector<WallLoad> wall_loads() const = 0;
};

// Per-grain gather over the pair records, plus walls, then (Kick) the second
// half kick. Pair records of grain i: rows as first grain in pair order, then
// its pairs as second grain in pair order.
template <class Physics, bool Kick, class WallContacts>
void gather_forces(const GrainState& s, const PairList& list, const DeviceView<PairForce*>& forces,
                   const DeviceView<ContactDissipation*>& pair_lost, const DeviceView<ContactDissipation*>& grain_lost,
                   const DeviceView<ContactDissipation*>& grain_lost_last, const WallContacts& walls,
                   const Vec3 gravity, const Real dt, const Real history_dt, const Real prediction_dt) {
  auto row_offset = list.row_offset;
  auto as_second_offset = list.as_second_offset;
  auto as_second_pair = list.as_second_pair;
  auto force = s.force;
  auto torque = s.torque;
  auto velocity = s.velocity;
  auto angular_velocity = s.angular_velocity;
  auto orientation = s.orientation;
  auto mass = s.mass;
  auto inertia = s.principal_inertia;
  const Real h = Real(0.5) * dt;
  Kokkos::parallel_for(
      "talus::step::gather_kick", Kokkos::RangePolicy<ExecSpace>(0, s.count), KOKKOS_LAMBDA(const int i) {
        // nvcc: a capture first used inside `if constexpr` is an error; name them here.
        (void)pair_lost;
        (void)walls;
        (void)grain_lost;
        (void)grain_lost_last;
        (void)velocity;
        (void)angular_velocity;
        (void)orientation;
        (void)mass;
        (void)inertia;
        (void)gravity;
        (void)h;
        (void)history_dt;
        (void)prediction_dt;
        Vec3 f{0, 0, 0}, t{0, 0, 0};
        ContactDissipation lost{0, 0};
        for (int k = row_offset(i); k < row_offset(i + 1); ++k) {
          const PairForce& rec = forces(k);
          f -= rec.force_on_second;
          t += rec.torque_on_first;
          if constexpr (Physics::track_energy) {
            lost.damping += pair_lost(k).damping;
            lost.friction += pair_lost(k).friction;
          }
        }
        for (int m = as_second_offset(i); m < as_second_offset(i + 1); ++m) {
          const PairForce& rec = forces(as_second_pair(m));
          f += rec.force_on_second;
          t += rec.torque_on_second;
        }
        if constexpr (Physics::walls) walls.add(i, history_dt, prediction_dt, f, t, lost);
        (void)history_dt;
        (void)prediction_dt;
        if constexpr (Physics::track_energy) {
          // The dashpot's loss is a rate at t + dt: integrate it by the
          // trapezoid, as velocity Verlet applies that force (half in this
          // step's second kick, half in the next one's first). The friction
          // loss is already the work over [t, t + dt] (contact_law.hpp).
          ContactDissipation total = grain_lost(i);
          const ContactDissipation last = grain_lost_last(i);
          total.damping += Real(0.5) * (last.damping + lost.damping);
          total.friction += lost.friction;
          grain_lost(i) = total;
          grain_lost_last(i) = lost;
        }
        force(i) = f;
        torque(i) = t;
        if constexpr (Kick) {
          Vec3 v = velocity(i), w = angular_velocity(i);
          half_kick(h, mass(i), inertia(i), orientation(i), f, t, gravity, v, w);
          velocity(i) = v;
          angular_velocity(i) = w;
        }
        (void)h;
      });
}

struct NoWallContacts {};

inline Real max_bounding_radius(const GrainState& s) {
  Real r_max = 0;
  auto radius = s.bounding_radius;
  Kokkos::parallel_reduce(
      "talus::step::max_radius", Kokkos::RangePolicy<ExecSpace>(0, s.count),
      KOKKOS_LAMBDA(const int i, Real& m) {
        if (radius(i) > m) m = radius(i);
      },
      Kokkos::Max<Real>(r_max));
  return r_max;
}

template <class Physics>
class Step final : public StepEngine {
 public:
  using Contacts = typename Physics::Family::template Contacts<Physics>;
  using Setup = typename Physics::Family::Setup;

  Step(GrainState state, const std::vector<RigidWall>& walls, MaterialTable table, const StepSettings& settings,
       const Setup& setup)
      : s_(std::move(state)),
        table_(std::move(table)),
        settings_(settings),
        bins_(make_grid_spec(settings.domain_lo, settings.domain_hi, 2 * max_bounding_radius(s_) + settings.skin),
              s_.count),
        box_(periodic_box(settings)),
        image_("grain_periodic_image", box_.any() ? s_.count : 0),
        lists_{PairList(s_.count, settings.pair_capacity, box_, image_),
               PairList(s_.count, settings.pair_capacity, box_, image_)},
        contacts_(s_, settings.pair_capacity, walls, setup) {
    if (!(settings.dt > 0)) throw std::invalid_argument("Step: time step must be > 0");
    if (box_.any()) {
      const int cells[3] = {bins_.grid.nx, bins_.grid.ny, bins_.grid.nz};
      const char* names[3] = {"x", "y", "z"};
      for (int a = 0; a < 3; ++a)
        if (box_.periodic[a] && cells[a] < 3)
          throw std::invalid_argument(std::string("Step: the periodic ") + names[a] +
                                      " extent holds fewer than 3 cells of the largest bounding diameter plus "
                                      "the skin: a grain could meet its own image; lengthen the period");
      wrap_positions(s_.position, image_, box_);
      contacts_.set_periodic(image_, box_);
    }
    if (!(settings.skin > 0)) throw std::invalid_argument("Step: pair list skin must be > 0");
    if (Physics::walls != !walls.empty())
      throw std::invalid_argument("Step: the physics policy's walls flag does not match the walls given");
    walls_ = walls;
    if (any_motion(settings.wall_motions)) {
      if (settings.wall_motions.size() != walls.size())
        throw std::invalid_argument("Step: one wall motion per wall (empty for a still wall)");
      walls_move_ = true;
      contacts_.set_walls(walls_at(walls_, settings_.wall_motions, 0));
    }
    if (settings.record_wall_loads && !walls.empty())
      wall_loads_ = DeviceView<WallLoad**>("wall_loads", s_.count, walls.size());
    if constexpr (Physics::track_energy) {
      grain_lost_ = DeviceView<ContactDissipation*>("grain_lost", s_.count);
      grain_lost_last_ = DeviceView<ContactDissipation*>("grain_lost_last", s_.count);
    }
    if (!settings.meshes.empty()) {
      for (const MeshWallInput& m : settings.meshes)
        if (m.wall < 0 || m.wall >= static_cast<int>(walls.size()) || walls[m.wall].shape != WallShape::Mesh)
          throw std::invalid_argument("Step: a mesh names a wall row that is not a mesh wall");
      mesh_ = build_mesh_walls(settings.meshes, max_bounding_radius(s_));
      if (walls_move_) {
        auto moves = Kokkos::create_mirror_view(mesh_.mesh_moves);
        for (std::size_t k = 0; k < settings.meshes.size(); ++k) {
          const WallMotion& motion = settings.wall_motions[settings.meshes[k].wall];
          moves(k) = motion.empty() ? 0 : 1;
          if (!motion.empty()) moving_meshes_.push_back(static_cast<int>(k));
        }
        Kokkos::deep_copy(mesh_.mesh_moves, moves);
        mesh_.moving = !moving_meshes_.empty();
        place_meshes(walls_at(walls_, settings_.wall_motions, 0));
      }
      mesh_history_ = MeshContactHistory(s_.count, Physics::friction);
      contacts_.set_meshes(mesh_, mesh_history_);
    }
    rebuild();
    // Forces at t = 0 for the first half kick; history does not grow (dt 0).
    contacts_.evaluate(s_, lists_[current_], table_, 0, 0);
    gather<false>(0, true);
    mesh_history_.check();
  }

  void advance(long steps) override {
    const Real dt = settings_.dt;
    const Real half_skin2 = Real(0.25) * settings_.skin * settings_.skin;
    for (long n = 0; n < steps; ++n) {
      const Real moved2 = kick_drift(s_, lists_[current_].reference_position, settings_.gravity, dt, box_, image_);
      if (moved2 > half_skin2) rebuild();
      ++steps_done_;
      if (walls_move_) {  // the forces are those at t + dt: so are the walls
        const std::vector<RigidWall> posed = walls_at(walls_, settings_.wall_motions, static_cast<Real>(steps_done_) * dt);
        contacts_.set_walls(posed);
        place_meshes(posed);
      }
      contacts_.evaluate(s_, lists_[current_], table_, dt, Real(0.5) * dt);
      gather<true>(dt, n == steps - 1);
    }
    mesh_history_.check();  // once an advance: a grain beyond its mesh contact slots stops the run
  }

  EnergyReport energy() const override {
    EnergyReport r;
    measure_grain_energy(s_, settings_.gravity, r, image_, box_);
    contacts_.measure(s_, lists_[current_], table_, r);
    if (mesh_.triangle_count > 0) mesh_history_.measure(r);
    if constexpr (Physics::track_energy) measure_dissipation(grain_lost_, r);
    return r;
  }

  const GrainState& state() const override { return s_; }
  long rebuild_count() const override { return rebuilds_; }
  ContactWork contact_work() const override { return contacts_.work(); }
  int pair_count() const override { return lists_[current_].pair_count; }
  int pair_capacity() const override { return lists_[current_].capacity; }
  long pair_growths() const override { return pair_growths_; }
  std::string physics_name() const override { return Physics::name(); }

  void rebuild_now() override { rebuild(); }

  EngineState export_state() const override {
    EngineState out;
    out.integers["grain_count"] = {s_.count};
    out.reals["grain.position"] = state_io::export_rows(s_.position);
    out.reals["grain.orientation"] = state_io::export_rows(s_.orientation);
    out.reals["grain.velocity"] = state_io::export_rows(s_.velocity);
    out.reals["grain.angular_velocity_body"] = state_io::export_rows(s_.angular_velocity);
    out.reals["grain.force"] = state_io::export_rows(s_.force);
    out.reals["grain.torque"] = state_io::export_rows(s_.torque);
    if constexpr (Physics::track_energy) {
      out.reals["energy.lost"] = state_io::export_rows(grain_lost_);
      out.reals["energy.lost_last"] = state_io::export_rows(grain_lost_last_);
    }
    contacts_.export_history(lists_[current_], out);
    if (mesh_.triangle_count > 0) {  // what the energy report reads, as of the last step
      out.reals["contacts.mesh_elastic"] = state_io::export_rows(mesh_history_.elastic);
      out.reals["contacts.mesh_deepest"] = state_io::export_rows(mesh_history_.deepest);
      auto touching = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), mesh_history_.touching);
      out.integers["contacts.mesh_touching"] =
          std::vector<std::int64_t>(touching.data(), touching.data() + touching.extent(0));
    }
    if (mesh_history_.count.extent(0) > 0) {
      auto count = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), mesh_history_.count);
      out.integers["contacts.mesh_count"] = std::vector<std::int64_t>(count.data(), count.data() + count.extent(0));
      auto key = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), mesh_history_.key);
      auto xi = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), mesh_history_.xi);
      auto point = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), mesh_history_.point);
      std::vector<std::int64_t> keys;
      std::vector<double> values, points;
      for (std::size_t i = 0; i < key.extent(0); ++i)
        for (std::size_t k = 0; k < key.extent(1); ++k) {
          keys.push_back(static_cast<std::int64_t>(key(i, k)));
          state_io::put(values, xi(i, k));
          state_io::put(points, point(i, k));
        }
      out.integers["contacts.mesh_key"] = keys;
      out.reals["contacts.mesh_xi"] = values;
      out.reals["contacts.mesh_point"] = points;
    }
    if (walls_move_) out.integers["clock.steps"] = {steps_done_};  // where the moving walls are
    if (box_.any()) out.reals["grain.periodic_image"] = state_io::export_rows(image_);
    return out;
  }

  void import_state(const EngineState& in) override {
    if (in.integer_block("grain_count") != std::vector<std::int64_t>{s_.count})
      throw std::runtime_error("engine state: grain count differs from this scene's " + std::to_string(s_.count));
    state_io::import_rows(s_.position, in.real_block("grain.position"), "grain.position");
    state_io::import_rows(s_.orientation, in.real_block("grain.orientation"), "grain.orientation");
    state_io::import_rows(s_.velocity, in.real_block("grain.velocity"), "grain.velocity");
    state_io::import_rows(s_.angular_velocity, in.real_block("grain.angular_velocity_body"),
                           "grain.angular_velocity_body");
    state_io::import_rows(s_.force, in.real_block("grain.force"), "grain.force");
    state_io::import_rows(s_.torque, in.real_block("grain.torque"), "grain.torque");
    if constexpr (Physics::track_energy) {
      state_io::import_rows(grain_lost_, in.real_block("energy.lost"), "energy.lost");
      state_io::import_rows(grain_lost_last_, in.real_block("energy.lost_last"), "energy.lost_last");
    }
    if (box_.any()) {
      const std::vector<double>& image = in.real_block("grain.periodic_image");
      for (const double n : image)
        if (!(std::fabs(n) < 4503599627370496.0) || n != std::floor(n))  // whole numbers below 2^52
          throw std::runtime_error("engine state: grain.periodic_image must hold whole numbers of periods");
      state_io::import_rows(image_, image, "grain.periodic_image");
    }
    if (walls_move_) {
      const std::vector<std::int64_t>& steps = in.integer_block("clock.steps");
      if (steps.size() != 1 || steps[0] < 0) throw std::runtime_error("engine state: clock.steps must be one count");
      steps_done_ = steps[0];
      const std::vector<RigidWall> posed = walls_at(walls_, settings_.wall_motions,
                                                    static_cast<Real>(steps_done_) * settings_.dt);
      contacts_.set_walls(posed);
      place_meshes(posed);
    }
    rebuild();
    contacts_.import_history(lists_[current_], in);
    if (mesh_.triangle_count > 0) {
      state_io::import_rows(mesh_history_.elastic, in.real_block("contacts.mesh_elastic"), "contacts.mesh_elastic");
      state_io::import_rows(mesh_history_.deepest, in.real_block("contacts.mesh_deepest"), "contacts.mesh_deepest");
      const std::vector<std::int64_t>& touching = in.integer_block("contacts.mesh_touching");
      if (touching.size() != mesh_history_.touching.extent(0))
        throw std::runtime_error("engine state: contacts.mesh_touching has the wrong size");
      auto host = Kokkos::create_mirror_view(mesh_history_.touching);
      for (std::size_t i = 0; i < touching.size(); ++i) host(i) = static_cast<int>(touching[i]);
      Kokkos::deep_copy(mesh_history_.touching, host);
    }
    if (mesh_history_.count.extent(0) > 0) {
      const std::vector<std::int64_t>& counts = in.integer_block("contacts.mesh_count");
      if (counts.size() != mesh_history_.count.extent(0))
        throw std::runtime_error("engine state: contacts.mesh_count has the wrong size");
      auto count = Kokkos::create_mirror_view(mesh_history_.count);
      for (std::size_t i = 0; i < counts.size(); ++i) {
        if (counts[i] < 0 || counts[i] > kMeshContactsPerGrain)
          throw std::runtime_error("engine state: contacts.mesh_count out of range");
        count(i) = static_cast<int>(counts[i]);
      }
      Kokkos::deep_copy(mesh_history_.count, count);
      const std::vector<std::int64_t>& keys = in.integer_block("contacts.mesh_key");
      const std::vector<double>& values = in.real_block("contacts.mesh_xi");
      const std::vector<double>& points = in.real_block("contacts.mesh_point");
      const std::size_t slots = mesh_history_.key.extent(0) * mesh_history_.key.extent(1);
      if (keys.size() != slots) throw std::runtime_error("engine state: contacts.mesh_key has the wrong size");
      state_io::check_size(values, 3 * slots, "contacts.mesh_xi");
      state_io::check_size(points, 3 * slots, "contacts.mesh_point");
      auto key = Kokkos::create_mirror_view(mesh_history_.key);
      auto xi = Kokkos::create_mirror_view(mesh_history_.xi);
      auto point = Kokkos::create_mirror_view(mesh_history_.point);
      std::size_t at = 0;
      for (std::size_t i = 0; i < key.extent(0); ++i)
        for (std::size_t k = 0; k < key.extent(1); ++k, ++at) {
          key(i, k) = static_cast<std::uint64_t>(keys[at]);
          xi(i, k) = state_io::vec3_at(values, at);
          point(i, k) = state_io::vec3_at(points, at);
        }
      Kokkos::deep_copy(mesh_history_.key, key);
      Kokkos::deep_copy(mesh_history_.xi, xi);
      Kokkos::deep_copy(mesh_history_.point, point);
    }
  }

  std::vector<RigidWall> walls() const override {
    return walls_move_ ? walls_at(walls_, settings_.wall_motions, static_cast<Real>(steps_done_) * settings_.dt)
                       : walls_;
  }
  std::vector<RigidWall> walls_at_time(const Real t) const override {
    return walls_move_ ? walls_at(walls_, settings_.wall_motions, t) : walls_;
  }

  std::vector<WallLoad> wall_loads() const override {
    return wall_loads_.extent(0) > 0 ? sum_wall_loads(wall_loads_) : std::vector<WallLoad>{};
  }

  std::vector<PairForceRecord> touching_pair_forces() const override {
    const PairList& list = lists_[current_];
    const int n = list.pair_count;
    auto first = state_io::host_prefix(list.first, n);
    auto second = state_io::host_prefix(list.second, n);
    auto records = state_io::host_prefix(contacts_.forces, n);
    std::vector<PairForceRecord> out;
    for (int k = 0; k < n; ++k) {
      const PairForce& r = records(k);
      if (!state_io::any_bit(r.force_on_second) && !state_io::any_bit(r.torque_on_first) &&
          !state_io::any_bit(r.torque_on_second))
        continue;
      out.push_back({first(k), second(k), {r.force_on_second.x, r.force_on_second.y, r.force_on_second.z}});
    }
    return out;
  }

 private:
  // dt = 0 primes the forces at t = 0 (no kick, no history growth, full-step
  // velocities need no prediction).
  // record_loads: store each grain's wall loads (where they are recorded).
  template <bool Kick>
  void gather(Real dt, bool record_loads) {
    const Real history_dt = dt, prediction_dt = Real(0.5) * dt;
    const WallLoadRecorder recorder{wall_loads_, record_loads && wall_loads_.extent(0) > 0};
    if constexpr (Physics::walls)
      gather_forces<Physics, Kick>(s_, lists_[current_], contacts_.forces, contacts_.pair_lost, grain_lost_,
                                   grain_lost_last_, contacts_.wall_contacts(s_, table_, settings_.gravity, recorder),
                                   settings_.gravity, dt, history_dt, prediction_dt);
    else
      gather_forces<Physics, Kick>(s_, lists_[current_], contacts_.forces, contacts_.pair_lost, grain_lost_,
                                   grain_lost_last_, NoWallContacts{}, settings_.gravity, dt, history_dt,
                                   prediction_dt);
    (void)recorder;
  }

  // The moving meshes' frames from their walls' poses: the shift is the
  // reference point's displacement, the turn the wall's rotation since t = 0.
  void place_meshes(const std::vector<RigidWall>& posed) {
    if (moving_meshes_.empty()) return;
    auto frames = Kokkos::create_mirror_view(mesh_.mesh_frame);
    for (const int k : moving_meshes_) {
      const MeshWallInput& in = settings_.meshes[static_cast<std::size_t>(k)];
      const RigidWall& w = posed[in.wall];
      MeshFrame f;
      f.point = walls_[in.wall].point;
      f.shift = w.point - walls_[in.wall].point;
      f.turn = w.turn;
      for (const WallMotionSegment& seg : settings_.wall_motions[in.wall])
        f.turns = f.turns || seg.angular_velocity.x != 0 || seg.angular_velocity.y != 0 || seg.angular_velocity.z != 0;
      if (w.moving) {
        f.velocity = w.velocity;
        f.angular_velocity = w.angular_velocity;
        f.pivot = w.pivot;
      }
      frames(k) = f;
    }
    Kokkos::deep_copy(mesh_.mesh_frame, frames);
  }

  // The candidate pairs need more slots than the lists hold: room for a
  // quarter more (so that growth is rare) in both lists and every per-pair
  // buffer, the current list and its history kept. Capacities never change
  // a run's arithmetic: the bits are those of a run that had the room from
  // the start.
  void grow_pairs(const int needed) {
    const long wanted = static_cast<long>(needed) + needed / 4;
    const int capacity = static_cast<int>(std::min<long>(wanted, std::numeric_limits<int>::max()));
    try {
      lists_[0].reserve_pairs(capacity);
      lists_[1].reserve_pairs(capacity);
      contacts_.grow_pairs(capacity);
    } catch (const std::exception& e) {
      throw std::runtime_error("candidate pair buffer: the pair list needs " + std::to_string(needed) +
                               " candidate pairs and room for " + std::to_string(capacity) +
                               " could not be allocated (" + e.what() +
                               "); the run is larger than this device's memory: run fewer grains or on a "
                               "device with more memory");
    }
    settings_.pair_capacity = capacity;
    ++pair_growths_;
  }

  static PeriodicBox periodic_box(const StepSettings& st) {
    PeriodicBox b;
    for (int a = 0; a < 3; ++a) b.periodic[a] = st.periodic[a] ? 1 : 0;
    b.lo = st.domain_lo;
    b.length = st.domain_hi - st.domain_lo;
    return b;
  }

  void rebuild() {
    const int outside = bin_grains(s_.position, bins_);
    if (outside >= 0) {
      Vec3 p;
      Kokkos::deep_copy(p, Kokkos::subview(s_.position, outside));
      std::ostringstream msg;
      msg << "grain " << outside << " at (" << p.x << ", " << p.y << ", " << p.z
          << ") m left the simulation domain [(" << settings_.domain_lo.x << ", " << settings_.domain_lo.y << ", "
          << settings_.domain_lo.z << "), (" << settings_.domain_hi.x << ", " << settings_.domain_hi.y << ", "
          << settings_.domain_hi.z << ")]; enlarge the domain or contain the grains with walls";
      throw GrainLeftDomain(msg.str(), outside);
    }
    PairList& fresh = lists_[1 - current_];
    int needed = build_pair_list(bins_, s_.position, s_.bounding_radius, settings_.skin, fresh);
    if (needed > fresh.capacity) {
      grow_pairs(needed);
      needed = build_pair_list(bins_, s_.position, s_.bounding_radius, settings_.skin, fresh);
    }
    const HistoryStatus st = contacts_.on_rebuild(lists_[current_], fresh);
    if (!st.ok) throw std::runtime_error(st.message());
    current_ = 1 - current_;
    ++rebuilds_;
  }

  GrainState s_;
  MaterialTable table_;
  StepSettings settings_;
  CellBins bins_;
  PeriodicBox box_;
  DeviceView<Vec3*> image_;  // periods removed from each grain's position (periodic axes only)
  PairList lists_[2];
  int current_ = 0;
  Contacts contacts_;
  DeviceView<ContactDissipation*> grain_lost_;       // running totals (TrackEnergy)
  DeviceView<ContactDissipation*> grain_lost_last_;  // the last step's (TrackEnergy)
  long rebuilds_ = 0;
  long pair_growths_ = 0;
  std::vector<RigidWall> walls_;  // at t = 0
  bool walls_move_ = false;
  std::int64_t steps_done_ = 0;   // since t = 0, resumes included
  DeviceView<WallLoad**> wall_loads_;  // [grain][wall], where recorded
  MeshWalls mesh_;                      // the mesh walls' triangles, where the scene has them
  std::vector<int> moving_meshes_;      // meshes (mesh_'s order) with a prescribed motion
  MeshContactHistory mesh_history_;     // their contacts' springs (friction)
};

}  // namespace talus
