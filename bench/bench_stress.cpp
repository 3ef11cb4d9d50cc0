#include "bench_stress.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include <fmt/format.h>

#include "tangible/collision/hybrid_detector.h"
#include "tangible/collision/pop_through_oracle.h"
#include "tangible/haptics/force_model.h"
#include "tangible/io/mesh_file.h"
#include "tangible/prep/haptic_model.h"
#include "tangible/sample/make_sample.h"
#include "trajectories.h"

namespace tangible::bench {

namespace {

// The largest force step allowed between two ticks in contact while the HIP moves less than
// `sliding_mm_per_tick` (see run_stress_benchmark's summary for the reasoning).
struct StepBound {
  double stiffness_N_per_mm, static_friction, dynamic_friction, max_force_N, sliding_mm;
  double value() const {
    return stiffness_N_per_mm * (1 + static_friction) * sliding_mm + (static_friction - dynamic_friction) * max_force_N;
  }
};

struct PopRecord {
  std::string kind;
  std::uint64_t tick = 0;
  PopThroughCheck check;
  ContactReport report;
};

struct StepRecord {
  std::uint64_t tick = 0;
  double step_N = 0, hip_step_mm = 0, proxy_step_mm = 0, depth_before_mm = 0, depth_mm = 0;
  double force_before_N = 0, force_N = 0, turn_deg = 0;  // magnitudes and the angle between the two forces
  PrimitiveRef before, after;
  DetectPath path_before = DetectPath::kFree, path = DetectPath::kFree;
};

struct KindStats {
  std::string kind;
  std::uint64_t ticks = 0, contact_ticks = 0, pop_throughs = 0, nan_forces = 0, sliding_ticks = 0, over_bound = 0;
  double max_hip_mm_per_tick = 0, max_depth_mm = 0;
  double max_unclamped_step_N = 0;  // sliding steps where neither force reached the clamp
  std::uint64_t unclamped_over_bound = 0;
  // The same steps of the force before the force-rate limit (what the spring and friction
  // alone would send), and the contact ticks the limit cut.
  double max_unlimited_step_N = 0;
  std::uint64_t unlimited_over_bound = 0, rate_limited_ticks = 0;
  StepRecord worst_step;
  std::vector<double> ns;
};

double percentile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return 0;
  return sorted[std::min(sorted.size() - 1, static_cast<std::size_t>(q * static_cast<double>(sorted.size())))];
}

// One trajectory through the detector and the force model as ServoWorld uses them (the
// smooth preset at the device scale, 1 ms ticks), judged each tick by the oracle.
KindStats run_one(const HapticModel& model, const PopThroughOracle& oracle, const Trajectory& t, const ForceParams& params,
                  const StepBound& bound, std::vector<PopRecord>& pops) {
  KindStats s;
  s.kind = t.name;
  s.ns.reserve(t.hip.size());
  HybridDetector detector(model.mesh, model.grid, {}, &model.surface_cells);
  ForceModel force(model.mesh, params);
  detector.reset(t.hip.front());
  const double scale = params.mm_per_world_unit;
  Vec3f last_proxy = t.hip.front(), last_hip = t.hip.front(), last_force = Vec3f::Zero(),
        last_unlimited = Vec3f::Zero();
  bool last_contact = false;
  ContactReport last_report;
  for (std::size_t i = 1; i < t.hip.size(); ++i) {
    const Vec3f& hip = t.hip[i];
    const auto t0 = std::chrono::steady_clock::now();
    const ContactReport report = detector.detect(hip);
    const ForceSample fs = force.compute(report, 1e-3f);
    const auto t1 = std::chrono::steady_clock::now();
    s.ns.push_back(static_cast<double>(std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count()));
    ++s.ticks;
    s.contact_ticks += report.contact ? 1 : 0;
    if (report.contact) s.max_depth_mm = std::max(s.max_depth_mm, static_cast<double>(report.depth) * scale);
    const PopThroughCheck check = oracle.check(last_proxy, hip, report.contact, report.proxy);
    if (check.verdict != PopThrough::kNone) {
      ++s.pop_throughs;
      if (pops.size() < 20) pops.push_back({t.name, i, check, report});
    }
    if (fs.invalid || !fs.force_N.allFinite()) ++s.nan_forces;
    s.rate_limited_ticks += fs.rate_limited ? 1 : 0;
    const double hip_mm = static_cast<double>((hip - last_hip).norm()) * scale;
    s.max_hip_mm_per_tick = std::max(s.max_hip_mm_per_tick, hip_mm);
    if (report.contact && last_contact && hip_mm < bound.sliding_mm) {
      ++s.sliding_ticks;
      const double step = static_cast<double>((fs.force_N - last_force).norm());
      if (step > bound.value()) ++s.over_bound;
      const double unlimited_step = static_cast<double>((fs.unlimited_force_N - last_unlimited).norm());
      s.max_unlimited_step_N = std::max(s.max_unlimited_step_N, unlimited_step);
      if (unlimited_step > bound.value()) ++s.unlimited_over_bound;
      if (!fs.clamped && last_force.norm() < 0.999f * params.max_force_N) {
        s.max_unclamped_step_N = std::max(s.max_unclamped_step_N, step);
        if (step > bound.value()) ++s.unclamped_over_bound;
      }
      if (step > s.worst_step.step_N) {
        const double a = static_cast<double>(last_force.norm()), b = static_cast<double>(fs.force_N.norm());
        const double cosine = a > 0 && b > 0 ? static_cast<double>(last_force.dot(fs.force_N)) / (a * b) : 1.0;
        s.worst_step = {i,
                        step,
                        hip_mm,
                        static_cast<double>((report.proxy - last_proxy).norm()) * scale,
                        static_cast<double>(last_report.depth) * scale,
                        static_cast<double>(report.depth) * scale,
                        a,
                        b,
                        std::acos(std::clamp(cosine, -1.0, 1.0)) * 180 / 3.14159265358979,
                        last_report.primitive,
                        report.primitive,
                        last_report.path,
                        report.path};
      }
    }
    last_proxy = report.proxy;
    last_hip = hip;
    last_force = fs.force_N.allFinite() ? fs.force_N : Vec3f::Zero();
    last_unlimited = fs.unlimited_force_N.allFinite() ? fs.unlimited_force_N : Vec3f::Zero();
    last_contact = report.contact;
    last_report = report;
  }
  std::sort(s.ns.begin(), s.ns.end());
  return s;
}

// The mesh's preprocessed model, as `tangible prep` makes it (default options).
std::optional<HapticModel> stress_model(const std::string& which, const StressBenchOptions& o, std::string& label) {
  if (which == "monstree") {
    if (!std::filesystem::exists(o.monstree_path)) {
      std::cout << fmt::format("monstree: skipped, {} is absent\n", o.monstree_path);
      return std::nullopt;
    }
    Expected<TriangleMesh> raw = read_mesh(o.monstree_path);
    if (!raw) {
      std::cerr << "tangible-bench: " << raw.error().message() << "\n";
      return std::nullopt;
    }
    label = "monstree";
    return preprocess(*raw, PrepOptions{});
  }
  SampleOptions so;
  so.triangles = o.sample_triangles;
  so.seed = o.seed;
  const SampleScene scene = make_sample_scene(so);  // the mesh only: no photos are rendered
  label = "sample";
  return preprocess(scene.mesh, PrepOptions{});
}

}  // namespace

int run_stress_benchmark(const StressBenchOptions& options) {
  int exit_code = 0;
  const ForceParams smooth = ForceParams::smooth();
  const StepBound bound{smooth.stiffness_N_per_mm, smooth.static_friction, smooth.dynamic_friction, smooth.max_force_N,
                        options.sliding_mm_per_tick};
  std::cout << fmt::format(
      "# pop-through stress: {} ticks per mesh, seed {}, HybridDetector (default options) + ForceModel (smooth, "
      "1 ms ticks), every tick judged by PopThroughOracle\n"
      "# force-step bound while sliding (both ticks in contact, HIP < {} mm/tick): k (1 + mu_s) x {} mm + "
      "(mu_s - mu_d) x F_max = {:.3f} N; the preset's force-rate limit: {:.2f} N per 1 ms tick\n\n",
      options.ticks, options.seed, options.sliding_mm_per_tick, options.sliding_mm_per_tick, bound.value(),
      smooth.max_force_rate_N_per_ms);
  std::vector<std::string> rows;
  std::vector<PopRecord> pops;
  std::vector<std::string> worst;
  std::uint64_t steps_over_bound = 0;
  const double params_max_force = smooth.max_force_N;
  for (const std::string& which : options.meshes) {
    if (which != "monstree" && which != "sample") {
      std::cerr << "tangible-bench: --meshes takes monstree and sample, not " << which << "\n";
      return 2;
    }
    std::string label;
    const auto m0 = std::chrono::steady_clock::now();
    std::optional<HapticModel> model = stress_model(which, options, label);
    if (!model) {
      if (which == "monstree" && !std::filesystem::exists(options.monstree_path)) continue;
      return 2;
    }
    const double prep_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - m0).count();
    const HapticMesh& mesh = model->mesh;
    const double scale = options.device_box_mm / static_cast<double>((mesh.bbox_max() - mesh.bbox_min()).norm());
    ForceParams params = smooth;
    params.mm_per_world_unit = static_cast<float>(scale);
    StressTrajectoryOptions topt;
    topt.mm_per_world_unit = scale;
    topt.seed = options.seed;
    const PopThroughOracle oracle(mesh);
    topt.enters_surface = [&](const Vec3f& from, const Vec3f& to) { return oracle.first_front_crossing(from, to) != kInvalidId; };
    std::vector<Trajectory> trajectories;
    {
      // Ticks shared out between the kinds this mesh has (7, or fewer without rims or ridges).
      topt.ticks = 1;
      const std::size_t kinds = make_stress_trajectories(mesh, topt).size();
      topt.ticks = static_cast<std::uint32_t>((options.ticks + kinds - 1) / kinds + 1);
      trajectories = make_stress_trajectories(mesh, topt);
    }
    std::cout << fmt::format(
        "{}: {} faces, {} boundary edges, median edge {:.3f} mm at {:.1f} mm per world unit; made and preprocessed "
        "in {:.1f} s\n",
        label, mesh.face_count(), model->report.topology.boundary_edges,
        static_cast<double>(mesh.median_edge_length()) * scale, scale, prep_s);
    std::cout.flush();
    KindStats total;
    total.kind = "all";
    std::vector<double> all_ns;
    for (const Trajectory& t : trajectories) {
      const std::size_t before = pops.size();
      KindStats s = run_one(*model, oracle, t, params, bound, pops);
      for (std::size_t i = before; i < pops.size(); ++i) pops[i].kind = label + " " + pops[i].kind;
      rows.push_back(fmt::format("| {} | {} | {} | {} | {} | {} | {:.1f} | {:.1f} | {} | {:.3f} | {} | {:.3f} | {} | {:.3f} | {} | {} | {:.0f} | {:.0f} |",
                                 label, s.kind, s.ticks, s.contact_ticks, s.pop_throughs, s.nan_forces,
                                 s.max_hip_mm_per_tick, s.max_depth_mm, s.sliding_ticks, s.worst_step.step_N, s.over_bound, s.max_unclamped_step_N, s.unclamped_over_bound,
                                 s.max_unlimited_step_N, s.unlimited_over_bound, s.rate_limited_ticks,
                                 percentile(s.ns, 0.5),
                                 percentile(s.ns, 0.99)));
      const StepRecord& w = s.worst_step;
      if (w.step_N > 0)
        worst.push_back(fmt::format(
            "{} {}: largest sliding step {:.3f} N at tick {}: |F| {:.2f} -> {:.2f} N turned {:.0f} deg; HIP step {:.3f} mm, "
            "proxy step {:.3f} mm, depth {:.2f} -> {:.2f} mm; {} {} ({}) -> {} {} ({})",
            label, s.kind, w.step_N, w.tick, w.force_before_N, w.force_N, w.turn_deg, w.hip_step_mm, w.proxy_step_mm,
            w.depth_before_mm, w.depth_mm, to_string(w.before.kind), w.before.id, to_string(w.path_before),
            to_string(w.after.kind), w.after.id, to_string(w.path)));
      std::cerr << rows.back() << "\n";
      total.ticks += s.ticks;
      total.contact_ticks += s.contact_ticks;
      total.pop_throughs += s.pop_throughs;
      total.nan_forces += s.nan_forces;
      total.sliding_ticks += s.sliding_ticks;
      total.over_bound += s.over_bound;
      total.max_hip_mm_per_tick = std::max(total.max_hip_mm_per_tick, s.max_hip_mm_per_tick);
      total.max_depth_mm = std::max(total.max_depth_mm, s.max_depth_mm);
      total.max_unclamped_step_N = std::max(total.max_unclamped_step_N, s.max_unclamped_step_N);
      total.unclamped_over_bound += s.unclamped_over_bound;
      total.max_unlimited_step_N = std::max(total.max_unlimited_step_N, s.max_unlimited_step_N);
      total.unlimited_over_bound += s.unlimited_over_bound;
      total.rate_limited_ticks += s.rate_limited_ticks;
      if (s.worst_step.step_N > total.worst_step.step_N) total.worst_step = s.worst_step;
      all_ns.insert(all_ns.end(), s.ns.begin(), s.ns.end());
    }
    std::sort(all_ns.begin(), all_ns.end());
    rows.push_back(fmt::format("| **{}** | **all** | {} | {} | {} | {} | {:.1f} | {:.1f} | {} | {:.3f} | {} | {:.3f} | {} | {:.3f} | {} | {} | {:.0f} | {:.0f} |",
                               label, total.ticks, total.contact_ticks, total.pop_throughs, total.nan_forces,
                               total.max_hip_mm_per_tick, total.max_depth_mm, total.sliding_ticks, total.worst_step.step_N, total.over_bound,
                               total.max_unclamped_step_N, total.unclamped_over_bound, total.max_unlimited_step_N,
                               total.unlimited_over_bound, total.rate_limited_ticks,
                               percentile(all_ns, 0.5), percentile(all_ns, 0.99)));
    if (total.pop_throughs > 0 || total.nan_forces > 0) exit_code = 1;
    if (total.over_bound > 0) {
      steps_over_bound += total.over_bound;
      if (options.check_force_step) exit_code = 1;
    }
  }
  std::cout << "\n| mesh | trajectory | ticks | contact ticks | pop-throughs | NaN forces | max HIP mm/tick | max depth mm "
               "| sliding ticks | max force step sliding (N) | steps over bound | max step below the clamp (N) | over bound "
               "below the clamp | max step before the rate limit (N) | over bound before the rate limit | rate-limited "
               "ticks | p50 ns | p99 ns |\n"
               "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const std::string& r : rows) std::cout << r << "\n";
  std::cout << "\nTick cost: HybridDetector::detect + ForceModel::compute, steady_clock around both (the oracle is not "
               "counted). Sliding: both ticks in contact and the HIP moved less than "
            << options.sliding_mm_per_tick << " mm. Below the clamp: neither force at F_max = " << params_max_force
            << " N.\n";
  for (const std::string& w : worst) std::cout << w << "\n";
  for (const PopRecord& p : pops)
    std::cout << fmt::format("POP-THROUGH {} tick {}: {} (face {}), detector path {}, primitive {} {}, contact {}\n",
                             p.kind, p.tick, to_string(p.check.verdict), p.check.face, to_string(p.report.path),
                             to_string(p.report.primitive.kind), p.report.primitive.id, p.report.contact);
  if (steps_over_bound > 0)
    std::cout << fmt::format("FORCE STEP: {} sliding ticks stepped by more than {:.3f} N{}\n", steps_over_bound,
                             bound.value(), options.check_force_step ? "" : " (not failing the run: no --check-force-step)");
  if (exit_code != 0) std::cout << "FAILED (see above)\n";
  return exit_code;
}

}  // namespace tangible::bench
