// SPDX-License-Identifier: MIT
#include "skyobs/sim/missions/crop_mission.hpp"
#include "skyobs/msgs/decode.hpp"
#include "skyobs/util/atomic_file.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>
#include <opencv2/core/mat.hpp>
#include <skyobs/camera_image_t.hpp>
#include <skyobs/covisibility_graph_t.hpp>
#include <skyobs/keyframe_t.hpp>

#include "dsaam/identity.hpp"
#include "dsaam/system.hpp"
#include "skyobs/error_model/model_io.hpp"
#include "skyobs/math/constants.hpp"
#include "skyobs/sim/camera/down_camera.hpp"
#include "skyobs/sim/missions/crop_slam_config.hpp"
#include "skyobs/sim/missions/crop_snapshot.hpp"
#include "skyobs/sim/missions/guided_path_flight.hpp"
#include "skyobs/sim/missions/opencv_threads.hpp"
#include "skyobs/sim/random/rng.hpp"
#include "skyobs/slam/slam_node.hpp"
#include "skyobs/slam/trajectory_error.hpp"
#include "skyobs/slam/tum_trajectory.hpp"
#include "skyobs/util/json_number.hpp"

namespace skyobs::mission {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

using skyobs::math::kPi;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a + " " + b + " " + c;
}

// A keyframe position with its truth, as kept between keyframes for the loop figures.
struct KeyframePosition {
  long id;
  Eigen::Vector3d p_M;
  Eigen::Vector3d p_W;
};

std::vector<KeyframePosition> positions(const slam::MonocularSlam& slam,
                                        const std::map<std::int64_t, Eigen::Isometry3d>& truth) {
  std::vector<KeyframePosition> out;
  for (const auto& [id, kf] : slam.map().keyframes()) {
    out.push_back(
        KeyframePosition{id, kf->X_MC().translation(), truth.at(kf->frame().utime).translation()});
  }
  return out;
}

// [m] || (p^_end - p^_start) - (p_end - p_start) || (thesis eq. 3.5) with the estimate
// aligned on W by the Sim3 of the whole trajectory; NaN if a keyframe is missing or there
// are fewer than 3.
double relative_error(const std::vector<KeyframePosition>& traj, long start, long end) {
  if (traj.size() < 3) return std::nan("");
  std::vector<Eigen::Vector3d> p_M, p_W;
  const KeyframePosition* a = nullptr;
  const KeyframePosition* b = nullptr;
  for (const auto& k : traj) {
    p_M.push_back(k.p_M);
    p_W.push_back(k.p_W);
    if (k.id == start) a = &k;
    if (k.id == end) b = &k;
  }
  if (a == nullptr || b == nullptr) return std::nan("");
  const slam::AlignedError e = slam::absolute_trajectory_error(p_M, p_W);
  const Eigen::Vector3d d_est = e.scale * e.R * (b->p_M - a->p_M);
  return (d_est - (b->p_W - a->p_W)).norm();
}

json vec(const Eigen::Vector3d& v) {
  return json::array({v.x(), v.y(), v.z()});
}

void fill_image(const sim::camera::CameraImage& shot, const Eigen::Matrix3d& K,
                camera_image_t* msg) {
  const cv::Mat& im = shot.image;
  const int bpp = im.channels();
  msg->utime = shot.utime;
  msg->uav_id = 0;
  msg->width = im.cols;
  msg->height = im.rows;
  // The camera renders grey (CameraConfig::colour false) or BGR; messages carry RGB.
  msg->encoding = bpp == 1 ? static_cast<std::int32_t>(camera_image_t::ENCODING_MONO8)
                           : static_cast<std::int32_t>(camera_image_t::ENCODING_RGB8);
  msg->step = im.cols * bpp;
  msg->num_bytes = msg->step * im.rows;
  msg->data.resize(static_cast<std::size_t>(msg->num_bytes));
  for (int r = 0; r < im.rows; ++r) {
    const std::uint8_t* row = im.ptr<std::uint8_t>(r);
    std::uint8_t* out = msg->data.data() + static_cast<std::size_t>(r) * msg->step;
    if (bpp == 1) {
      std::copy(row, row + msg->step, out);
    } else {
      for (int u = 0; u < im.cols; ++u) {
        out[3 * u] = row[3 * u + 2];
        out[3 * u + 1] = row[3 * u + 1];
        out[3 * u + 2] = row[3 * u];
      }
    }
  }
  msg->fx = K(0, 0);
  msg->fy = K(1, 1);
  msg->cx = K(0, 2);
  msg->cy = K(1, 2);
  const Eigen::Quaterniond q(shot.X_WC.rotation());
  for (int i = 0; i < 3; ++i) msg->p_WC[i] = shot.X_WC.translation()[i];
  msg->q_WC[0] = q.w();
  msg->q_WC[1] = q.x();
  msg->q_WC[2] = q.y();
  msg->q_WC[3] = q.z();
}

// Relative pose error between consecutive keyframes of the aligned trajectory (evo_rpe,
// delta 1 frame): E_k = (Q_k^-1 Q_k+1)^-1 (P_k^-1 P_k+1), P the estimate, Q the truth.
void rpe(const std::vector<CropKeyframe>& kfs, double* trans_rmse, double* rot_rmse_deg) {
  double st = 0.0, sr = 0.0;
  std::size_t n = 0;
  for (std::size_t k = 0; k + 1 < kfs.size(); ++k) {
    const Eigen::Isometry3d dq = kfs[k].X_WC.inverse() * kfs[k + 1].X_WC;
    const Eigen::Isometry3d dp = kfs[k].X_WC_aligned.inverse() * kfs[k + 1].X_WC_aligned;
    const Eigen::Isometry3d e = dq.inverse() * dp;
    st += e.translation().squaredNorm();
    const double angle = Eigen::AngleAxisd(e.rotation()).angle() * 180.0 / kPi;
    sr += angle * angle;
    ++n;
  }
  *trans_rmse = n > 0 ? std::sqrt(st / static_cast<double>(n)) : std::nan("");
  *rot_rmse_deg = n > 0 ? std::sqrt(sr / static_cast<double>(n)) : std::nan("");
}

json stage_times_json(const slam::StageTimes& t) {
  return json{{"extraction", t.extraction},
              {"initialisation", t.initialisation},
              {"tracking", t.tracking},
              {"local_mapping", t.local_mapping},
              {"culling", t.culling},
              {"loop_detection", t.loop_detection},
              {"loop_correction", t.loop_correction},
              {"total", t.total()},
              {"parts",
               {{"tracking_pose_optimisation", t.pose_optimisation},
                {"tracking_local_map_search", t.local_map_search},
                {"local_mapping_bundle_adjustment", t.local_bundle_adjustment},
                {"loop_correction_global_ba_thread", t.global_ba_thread}}}};
}

// The SLAM's cumulative CPU times when a graph is published, with the map's size then: the
// differences between windows show which stage grows with the map.
json stage_window(const slam::SlamNode& node, double track_cpu_s) {
  const slam::Map& map = node.slam().map();
  return json{{"images", node.images()},
              {"keyframes", map.num_keyframes()},
              {"map_points", map.num_points()},
              {"track_cpu_s", track_cpu_s},
              {"local_map_frames", node.slam().local_map_totals().frames},
              {"local_map_keyframes_sum", node.slam().local_map_totals().keyframes},
              {"local_map_points_sum", node.slam().local_map_totals().points},
              {"stages_cpu_s", stage_times_json(node.slam().stage_times())}};
}

}  // namespace

void CropMissionOptions::validate() const {
  if (config_path.empty()) throw std::invalid_argument("crop mission: no mission file (--config)");
  if (!node.empty() && node != "camera" && node != "slam")
    throw std::invalid_argument("the crop mission has no node '" + node +
                                "'; its nodes: camera, slam");
  if (!node.empty() && transport == nullptr)
    throw std::invalid_argument("crop mission: node '" + node + "' alone needs a transport");
  if (overlap && !(*overlap >= 0.0 && *overlap < 1.0)) {
    throw std::invalid_argument(
        fmt::format("crop mission: overlap {}, expected in [0, 1)", *overlap));
  }
  if (turn_radius && !(*turn_radius > 0.0 && std::isfinite(*turn_radius))) {
    throw std::invalid_argument(
        fmt::format("crop mission: turn radius {} m, expected > 0", *turn_radius));
  }
  if (!(max_duration_s > 0.0)) {
    throw std::invalid_argument(
        fmt::format("crop mission: max duration {} s, expected > 0", max_duration_s));
  }
  if (!(l1_distance > 0.0 && std::isfinite(l1_distance))) {
    throw std::invalid_argument(
        fmt::format("crop mission: L1 distance {} m, expected > 0", l1_distance));
  }
  if (snapshot_every < 1) {
    throw std::invalid_argument(
        fmt::format("crop mission: snapshot every {} keyframes, expected >= 1", snapshot_every));
  }
  if (hessian_baseline_max_keyframes < 3) {
    throw std::invalid_argument(
        fmt::format("crop mission: Hessian baseline up to {} keyframes, expected >= 3",
                    hessian_baseline_max_keyframes));
  }
}

dsaam::RunIdentity crop_run_identity(const CropMissionOptions& o) {
  YAML::Node file;
  try {
    file = YAML::LoadFile(o.config_path);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(o.config_path + ": " + e.what());
  }
  // Every option a node's results depend on; not where the outputs go, nor the executor.
  const std::string text = fmt::format(
      "{}\noverlap {:a} radius {:a} seed {} max_duration {:a} l1 {:a} snapshot_every {} "
      "baseline {} baseline_max {}",
      YAML::Dump(file), o.overlap.value_or(-1.0), o.turn_radius.value_or(-1.0),
      o.seed ? std::to_string(*o.seed) : "file", o.max_duration_s, o.l1_distance, o.snapshot_every,
      o.hessian_baseline, o.hessian_baseline_max_keyframes);
  dsaam::RunIdentity id;
  id.config = dsaam::hash_name(text);
  return id;
}

// OpenCV on one thread for the mission's length (OpenCvOnOneThread, counted across
// concurrent missions). The SLAM's CPU times are its thread's: in a 20 s profile of a ring
// run's first minutes OpenCV's TBB worker took 11 % of a core, four fifths of it spinning
// (sched_yield). Results do not change with the thread count (OpenCV splits rows, not sums):
// checked on the ring's first 90 s, keyframes byte-identical.
CropRunResult run_crop_mission(const CropMissionOptions& options) {
  options.validate();
  return run_crop_mission(options, load_crop_mission_file(options.config_path));
}

CropRunResult run_crop_mission(const CropMissionOptions& options, const CropMissionFile& file) {
  options.validate();
  const OpenCvOnOneThread one_opencv_thread;
  const auto t_start = Clock::now();
  const std::string load_start = load_average();

  // The world: area, coverage plan, gusts, aircraft, camera (as `skyobs crop --fly-only`).
  // The whole file was read before: a bad key fails at once, not after minutes of flying.
  coverage::CoverageMission mission = file.mission;
  if (options.overlap) mission.coverage.overlap = *options.overlap;
  if (options.turn_radius) mission.coverage.turn_radius = *options.turn_radius;
  const sim::camera::SceneConfig& scene = file.scene;
  const slam::SlamConfig& slam_config = file.slam;
  const std::uint64_t seed = options.seed ? *options.seed : file.seed;
  const coverage::CoveragePlan plan = coverage::plan_coverage(mission.area, mission.coverage);
  const sim::gusts::VonKarmanParams& gust_params = file.gusts;
  const sim::gusts::VonKarmanGusts gust_field(gust_params, math::derive_seed(seed, "gusts"));
  const firmware::AircraftModel aircraft(file.aircraft);
  mission::GuidedFlightConfig flight_config;
  flight_config.executor.path_following.l1_distance = options.l1_distance;
  const mission::GuidedPathFlight flight(
      aircraft, mission::to_path_segments(plan.segments, mission.coverage.altitude),
      mission.airspeed, gust_field, flight_config);
  const auto t_flight = Clock::now();
  const mission::GuidedFlight flown = flight.fly(scene.camera.rate_hz, options.max_duration_s);
  const double flight_s = since(t_flight);
  const auto& samples = flown.samples;
  if (samples.size() < 2)
    throw std::runtime_error("crop mission: the flight gave fewer than 2 images");
  std::vector<std::int64_t> utimes;
  for (const auto& s : samples) utimes.push_back(std::llround(s.t * 1e6));

  auto ground = sim::camera::make_ground(scene);
  sim::camera::DownCamera camera(scene.camera, *ground);
  const Eigen::Matrix3d K = camera.intrinsics();

  slam::SlamNodeOptions node_options;
  node_options.graph_every = options.snapshot_every;
  node_options.first_image_us = utimes.front();
  node_options.last_image_us = utimes.back();
  auto slam_node = std::make_unique<slam::SlamNode>(slam_config, node_options);

  fs::path snapshot_dir;
  if (!options.out_dir.empty()) {
    snapshot_dir = fs::path(options.out_dir) / "snapshots";
    fs::create_directories(snapshot_dir);
  }

  // What the probes gather on the SLAM's thread.
  CropRunResult result;
  double render_s = 0.0, track_s = 0.0, track_cpu_s = 0.0, snapshot_s = 0.0;
  std::vector<KeyframePosition> before_keyframe;  // the map after the last keyframe step
  json loops = json::array();
  // The loop whose global BA is handed over (LoopCloserConfig::global_ba_handover_keyframes):
  // its record's error after the loop is measured again once the BA is merged.
  std::size_t pending_loop = 0;
  bool pending = false;
  auto settle_loop = [&](const slam::SlamNode& node, bool merged) {
    if (!pending) return;
    json& l = loops[pending_loop];
    const bool usable = merged && node.slam().loops().back().global_ba.converged;
    l["global_ba"] = !merged ? "cancelled" : usable ? "merged" : "failed";
    if (merged && !usable)
      l["global_ba_termination"] = node.slam().loops().back().global_ba.termination;
    if (usable) {
      // 100 keyframes on, culling may have removed the end keyframe: the last one before it
      // that is left stands in (the loop keyframe, a loop edge's, stays).
      const std::vector<KeyframePosition> now = positions(node.slam(), node.truth());
      long end = -1;
      for (const KeyframePosition& k : now) {
        if (k.id <= l["end_keyframe"].get<long>() && k.id != l["loop_keyframe"].get<long>())
          end = k.id;
      }
      const double e_after = relative_error(now, l["loop_keyframe"].get<long>(), end);
      l["end_keyframe_after_global_ba"] = end;
      l["end_to_start_after_m"] = util::json_number(e_after);
      l["improvement"] = util::json_number(l["end_to_start_before_m"].get<double>() / e_after);
    }
    pending = false;
  };
  json skipped_snapshots = json::array();
  json stage_windows = json::array();  // the stages' CPU times at each graph (every 100 keyframes)
  int lost_run = 0, longest_lost = 0, lost_images = 0;

  // Both nodes in this process (a System), or one of them over a transport of one node per
  // process (options.node), the other declared only so that both processes see the whole
  // topology.
  dsaam::System system;
  std::deque<dsaam::Node> declared;
  const bool one_node = !options.node.empty();
  auto add_node = [&](const std::string& name) -> dsaam::Node& {
    if (!one_node) return system.add_node(name);
    declared.emplace_back(name);
    return declared.back();
  };
  const slam::SlamFlows flows;
  dsaam::Node& camera_node = add_node("camera");
  std::size_t next_shot = 0;
  camera_node.publish<camera_image_t>(
      flows.images,
      [&](dsaam::Time t, camera_image_t& msg) {
        const auto t0 = Clock::now();
        const std::size_t k = next_shot++;
        const auto& s = samples[k];
        fill_image(camera.render(t, sim::camera::camera_pose(s.p_W, s.roll, s.pitch, s.yaw)), K,
                   &msg);
        render_s += since(t0);
        const dsaam::Time period = std::llround(1e6 / scene.camera.rate_hz);
        return k + 1 < utimes.size() ? utimes[k + 1] : t + period;
      },
      dsaam::OutputOptions{utimes.front(), dsaam::FlowType::kPrediction, {}});

  dsaam::Node& slam_dsaam = add_node("slam");
  slam::wire_slam_node(
      slam_dsaam, *slam_node, flows,
      [&](const camera_image_t& msg, const slam::SlamNode& node, double wall_s, double cpu_s) {
        track_s += wall_s;
        track_cpu_s += cpu_s;
        const slam::TrackResult& r = node.last();
        const bool tracked = r.status == slam::TrackingStatus::kTracking ||
                             r.status == slam::TrackingStatus::kInitialised;
        if (node.slam().initialised() && !tracked) {
          ++lost_images;
          longest_lost = std::max(longest_lost, ++lost_run);
        } else {
          lost_run = 0;
        }
        if (r.new_keyframe) {
          if (r.global_ba_merged) settle_loop(node, true);
          if (r.loop_closed) settle_loop(node, false);  // a newer loop dropped its BA
          if (r.loop_closed && !node.slam().loops().empty()) {
            const slam::LoopResult& loop = node.slam().loops().back();
            const std::vector<KeyframePosition> after = positions(node.slam(), node.truth());
            // The end of the trajectory before the loop: the keyframe before the closing one.
            const long end = before_keyframe.empty() ? -1 : before_keyframe.back().id;
            const double e_before = relative_error(before_keyframe, loop.loop_keyframe, end);
            const double e_after = relative_error(after, loop.loop_keyframe, end);
            loops.push_back(
                json{{"utime", msg.utime},
                     {"keyframe", loop.keyframe},
                     {"loop_keyframe", loop.loop_keyframe},
                     {"end_keyframe", end},
                     {"sim3_inliers", loop.sim3_inliers},
                     {"pose_inliers", loop.pose_inliers},
                     {"matches", loop.matches},
                     {"fused", loop.fused},
                     {"correction_per_path", util::json_number(loop.correction / loop.path)},
                     {"end_to_start_before_m", util::json_number(e_before)},
                     {"end_to_start_after_correction_m", util::json_number(e_after)},
                     {"end_to_start_after_m", util::json_number(e_after)},
                     {"improvement", util::json_number(e_before / e_after)},
                     {"global_ba", "in the loop's step"}});
            // Handed over: the record's error after it waits for the merge.
            pending = loop.global_ba_handed_over;
            if (pending) {
              pending_loop = loops.size() - 1;
              loops[pending_loop]["global_ba"] = "pending";
            }
            before_keyframe = after;
          } else {
            before_keyframe = positions(node.slam(), node.truth());
          }
        }
        if (options.progress)
          options.progress(1e-6 * static_cast<double>(msg.utime),
                           node.slam().map().num_keyframes());
      },
      [&](const covisibility_graph_t& graph, const slam::SlamNode& node) {
        stage_windows.push_back(stage_window(node, track_cpu_s));
        if (snapshot_dir.empty()) return;
        const auto t0 = Clock::now();
        const CropGraphSampleResult s =
            crop_graph_sample(node.slam(), node.truth(), options.hessian_baseline,
                              options.hessian_baseline_max_keyframes);
        CropSnapshot snap;
        snap.graph_id = graph.graph_id;
        snap.utime = graph.utime;
        snap.keyframes = s.sample.num_keyframes();
        snap.edges = static_cast<int>(s.sample.edges.size());
        snap.dropped_edges = s.dropped_edges;
        snap.dropped_keyframes = s.dropped_keyframes;
        snap.baseline = s.baseline;
        snap.baseline_message = s.baseline_message;
        if (s.ok) {
          char name[64];
          std::snprintf(name, sizeof name, "snapshot_%03lld.json",
                        static_cast<long long>(graph.graph_id));
          snap.path = (snapshot_dir / name).string();
          error_model::write_graph(snap.path, s.sample, mission.name);
          result.snapshots.push_back(snap);
        } else {
          skipped_snapshots.push_back(json{{"graph_id", graph.graph_id},
                                           {"utime", graph.utime},
                                           {"keyframes", node.slam().map().num_keyframes()},
                                           {"dropped_edges", snap.dropped_edges},
                                           {"dropped_keyframes", snap.dropped_keyframes},
                                           {"reason", s.message}});
        }
        snapshot_s += since(t0);
      });

  // Passive taps: what the flows carried (the report's graph is the last one published).
  std::size_t keyframe_messages = 0;
  covisibility_graph_t final_graph{};
  final_graph.graph_id = -1;
  auto on_emitted = [&](const std::string& flow, const dsaam::Message& m) {
    if (flow == flows.keyframes) ++keyframe_messages;
    if (flow == flows.graph)
      final_graph = *static_cast<const covisibility_graph_t*>(m.payload.get());
  };

  dsaam::RunOptions run_options;
  run_options.stop = utimes.back() + 1;
  run_options.executor = options.executor;
  run_options.pacing = options.pacing;
  run_options.stop_flag = options.stop_flag;
  // At whole seconds, + 1 us as `stop` above: the run of a flight of that duration.
  run_options.stop_align = 1000000;
  run_options.stop_margin = 1000000;
  run_options.stop_phase = 1;
  const auto t_run = Clock::now();
  dsaam::RunStats stats;
  if (!one_node) {
    system.tap({flows.keyframes, flows.graph}, on_emitted);
    stats = system.run(run_options);
  } else {
    dsaam::TopologyBuilder builder;
    for (const dsaam::Node& n : declared) n.declare(builder);
    const dsaam::Topology topology = builder.build();
    dsaam::Node& me = options.node == "camera" ? camera_node : slam_dsaam;
    dsaam::PeerOptions peer = options.peer;
    peer.pacing = options.pacing;
    const std::unique_ptr<dsaam::PeerTransport> transport =
        options.transport->make(options.node, peer);
    dsaam::Tap tap(on_emitted);
    if (&me == &slam_dsaam) {
      me.add_tap(flows.keyframes, tap);
      me.add_tap(flows.graph, tap);
    }
    transport->connect(topology);
    me.attach(topology, *transport, run_options.stop);
    transport->run(me);
    tap.finish();
    stats.messages = me.emitted();
    stats.timing = transport->timing(me);
    if (&me == &camera_node) {
      // The camera's process: its figures only; the SLAM's process writes the outputs.
      result.timing = json{{"node", "camera"},
                           {"render_s", render_s},
                           {"images", stats.messages},
                           {"run_s", since(t_run)},
                           {"wall_s", since(t_start)}};
      if (stats.timing.factor > 0) result.timing["realtime"] = json::parse(stats.timing.to_json());
      result.realtime = stats.timing;
      return result;
    }
  }
  // The last loop's global BA, if still handed over, into the final map.
  slam_node->finish();
  settle_loop(*slam_node, true);
  const double run_s = since(t_run);

  // The final map against the truth.
  const slam::SlamNode& node = *slam_node;
  const slam::MonocularSlam& slam = node.slam();
  std::vector<Eigen::Vector3d> p_M, p_W;
  for (const auto& [id, kf] : slam.map().keyframes()) {
    CropKeyframe k;
    k.id = id;
    k.utime = kf->frame().utime;
    k.X_MC = kf->X_MC();
    k.X_WC = node.truth().at(k.utime);
    result.keyframes.push_back(k);
    p_M.push_back(k.X_MC.translation());
    p_W.push_back(k.X_WC.translation());
  }
  json report;
  report["mission"] = mission.name;
  report["config"] = fs::path(file.path).filename().string();
  report["seed"] = seed;
  report["overlap"] = mission.coverage.overlap;
  report["turn_radius_m"] = mission.coverage.turn_radius;
  report["max_duration_s"] = util::json_number(options.max_duration_s);
  report["slam_settings"] = crop_slam_settings_json(slam_config);
  report["path_length_m"] = plan.length();
  report["flight_duration_s"] = samples.back().t;
  report["flight_complete"] = flown.stats.complete;
  report["path_following"] = flown.stats.summary();
  report["images"] = node.images();
  report["camera_rate_hz"] = scene.camera.rate_hz;
  report["image_size"] = json::array({scene.camera.width, scene.camera.height});
  report["keyframes"] = slam.map().num_keyframes();
  report["keyframes_made"] = node.keyframes_made();
  report["keyframe_messages"] = keyframe_messages;
  report["keyframes_culled"] = slam.culled_keyframes();
  report["map_points"] = slam.map().num_points();
  report["covisibility_edges"] = slam.map().covisibility_edges().size();
  // 1 unless the map left keyframes without covisible neighbours (the snapshots then keep
  // the largest component and count the others in dropped_keyframes).
  report["covisibility_components"] = slam.map().covisibility_components().size();
  int closed = 0;
  for (const auto& l : slam.loops()) closed += l.closed ? 1 : 0;
  report["loop_closures"] = closed;
  report["loops"] = loops;
  // Loops detected but not closed, with the test the candidate failed.
  json rejected = json::array();
  for (const auto& l : slam.rejected_loops())
    rejected.push_back(json{{"keyframe", l.keyframe}, {"message", l.message}});
  report["rejected_loops"] = rejected;
  report["tracking"] = node.status_counts();
  report["relocalisations"] = node.relocalisations();
  report["lost_images"] = lost_images;
  report["longest_lost_s"] = static_cast<double>(longest_lost) / scene.camera.rate_hz;
  report["graphs_published"] = node.graphs_published();
  json snaps = json::array();
  for (const auto& s : result.snapshots) {
    snaps.push_back(json{
        {"file", "snapshots/" + fs::path(s.path).filename().string()},
        {"graph_id", s.graph_id},
        {"utime", s.utime},
        {"keyframes", s.keyframes},
        {"edges", s.edges},
        {"dropped_edges", s.dropped_edges},
        {"dropped_keyframes", s.dropped_keyframes},
        {"baseline", s.baseline ? json("hessian")
                                : json(s.baseline_message.empty() ? "off" : s.baseline_message)}});
  }
  report["snapshots"] = snaps;
  report["skipped_snapshots"] = skipped_snapshots;

  json graph;
  graph["mission"] = mission.name;
  graph["seed"] = seed;
  graph["keyframes"] = json::array();
  graph["edges"] = json::array();
  if (p_M.size() >= 3) {
    const slam::AlignedError a = slam::absolute_trajectory_error(p_M, p_W);
    for (auto& k : result.keyframes) {
      k.X_WC_aligned = Eigen::Isometry3d::Identity();
      k.X_WC_aligned.linear() = a.R * k.X_MC.linear();
      k.X_WC_aligned.translation() = a.scale * a.R * k.X_MC.translation() + a.t;
    }
    double rpe_t = 0.0, rpe_r = 0.0;
    rpe(result.keyframes, &rpe_t, &rpe_r);
    report["ate_rmse_m"] = a.ate_rmse;
    report["ate_max_m"] = a.ate_max;
    report["trajectory_length_m"] = a.trajectory_length;
    report["ate_percent_of_length"] = 100.0 * a.ate_rmse / a.trajectory_length;
    report["sim3_scale"] = a.scale;
    report["rpe_trans_rmse_m"] = util::json_number(rpe_t);
    report["rpe_rot_rmse_deg"] = util::json_number(rpe_r);
    const auto& first = result.keyframes.front();
    const auto& last = result.keyframes.back();
    report["end_to_start_error_m"] =
        ((last.X_WC_aligned.translation() - first.X_WC_aligned.translation()) -
         (last.X_WC.translation() - first.X_WC.translation()))
            .norm();
    std::map<long, int> index;
    for (const auto& k : result.keyframes) {
      index[k.id] = static_cast<int>(graph["keyframes"].size());
      graph["keyframes"].push_back(json{{"id", k.id},
                                        {"t", 1e-6 * static_cast<double>(k.utime)},
                                        {"truth", vec(k.X_WC.translation())},
                                        {"aligned", vec(k.X_WC_aligned.translation())}});
    }
    // The edges as the last covisibility_graph_t carried them (the map at the end).
    for (const auto& e : final_graph.edges) {
      const auto i = index.find(e.keyframe_i);
      const auto j = index.find(e.keyframe_j);
      if (i != index.end() && j != index.end())
        graph["edges"].push_back(json::array({i->second, j->second, e.weight}));
    }
    json loop_edges = json::array();
    for (const auto& [i, j] : slam.map().loop_edges()) {
      if (index.count(i) && index.count(j))
        loop_edges.push_back(json::array({index.at(i), index.at(j)}));
    }
    graph["loop_edges"] = loop_edges;
  } else {
    for (const char* k :
         {"ate_rmse_m", "ate_max_m", "trajectory_length_m", "ate_percent_of_length", "sim3_scale",
          "rpe_trans_rmse_m", "rpe_rot_rmse_deg", "end_to_start_error_m"}) {
      report[k] = nullptr;
    }
  }
  // The one wall-time figure of the report (the issue asks for it there): images per wall
  // second spent tracking; everything else of the kind is in timing.json.
  report["frames_per_second"] = track_s > 0.0 ? node.images() / track_s : 0.0;

  json timing;
  timing["executor"] = options.executor == dsaam::Executor::kThreads ? "threads" : "single";
  timing["flight_s"] = flight_s;
  timing["render_s"] = render_s;
  timing["slam_track_s"] = track_s;
  timing["snapshots_s"] = snapshot_s;
  timing["run_s"] = run_s;
  timing["messages"] = stats.messages;
  timing["images"] = node.images();
  timing["slam_frames_per_second"] = report["frames_per_second"];
  timing["slam_track_cpu_s"] = track_cpu_s;
  timing["slam_stages_cpu_s"] = stage_times_json(slam_node->slam().stage_times());
  timing["slam_stage_windows"] = std::move(stage_windows);
  // Load-independent: images per CPU second of the SLAM, its thread's and those of the
  // global BAs handed over to threads of their own (what one core would have to give).
  const double ba_thread_cpu_s = slam_node->slam().stage_times().global_ba_thread;
  timing["slam_global_ba_thread_cpu_s"] = ba_thread_cpu_s;
  timing["slam_frames_per_cpu_second"] =
      track_cpu_s + ba_thread_cpu_s > 0.0 ? node.images() / (track_cpu_s + ba_thread_cpu_s) : 0.0;
  timing["render_frames_per_second"] = render_s > 0.0 ? node.images() / render_s : 0.0;
  timing["pipeline_frames_per_second"] = run_s > 0.0 ? node.images() / run_s : 0.0;
  timing["real_time_factor"] = samples.back().t / since(t_start);
  timing["load_average_start"] = load_start;
  timing["load_average_end"] = load_average();
  timing["wall_s"] = since(t_start);
  if (stats.timing.factor > 0) timing["realtime"] = json::parse(stats.timing.to_json());
  result.realtime = stats.timing;

  result.stopped_at = stats.stopped_at;
  result.stop_exact = stats.stop_exact;
  result.report = std::move(report);
  result.timing = std::move(timing);
  result.graph = std::move(graph);
  return result;
}

void write_crop_outputs(const std::string& dir, const CropRunResult& result, bool partial) {
  const fs::path out(dir);
  fs::create_directories(out);
  // Each file whole or not at all (util::write_file_atomically), and the report last: a
  // folder with a report.json holds every output of the run, whatever stopped the writing
  // (a full disk).
  auto write_text = [](const fs::path& path, const std::string& text) {
    util::write_file_atomically(path, text);
  };
  write_text(out / "timing.json", result.timing.dump(1) + "\n");
  write_text(out / "graph.json", result.graph.dump() + "\n");
  std::vector<slam::StampedPose> slam_poses, truth, aligned;
  for (const auto& k : result.keyframes) {
    slam_poses.push_back(slam::StampedPose{k.utime, k.X_MC});
    truth.push_back(slam::StampedPose{k.utime, k.X_WC});
    aligned.push_back(slam::StampedPose{k.utime, k.X_WC_aligned});
  }
  auto write_tum = [&out, &write_text](const char* name,
                                       const std::vector<slam::StampedPose>& poses) {
    std::ostringstream s;
    slam::write_tum(s, poses);
    write_text(out / name, s.str());
  };
  write_tum("keyframes_slam.tum", slam_poses);
  write_tum("keyframes_truth.tum", truth);
  write_tum("keyframes_aligned.tum", aligned);
  if (partial) {
    fs::remove(out / "report.json");
  } else {
    write_text(out / "report.json", result.report.dump(1) + "\n");
  }
}

std::string crop_summary(const CropRunResult& result) {
  const json& r = result.report;
  const json& t = result.timing;
  auto num = [&r](const char* k, const char* fmt_spec) -> std::string {
    return r.contains(k) && r[k].is_number()
               ? fmt::format(fmt::runtime(fmt_spec), r[k].get<double>())
               : "-";
  };
  std::string s;
  s += fmt::format(
      "crop {}: {} images over {:.1f} s (path {:.0f} m{}), {} keyframes ({} culled), {} map "
      "points\n",
      r["mission"].get<std::string>(), r["images"].get<int>(), r["flight_duration_s"].get<double>(),
      r["path_length_m"].get<double>(),
      r["flight_complete"].get<bool>() ? ", complete" : ", partial",
      r["keyframes"].get<std::size_t>(), r["keyframes_culled"].get<int>(),
      r["map_points"].get<std::size_t>());
  s += fmt::format("ATE {} m RMSE over {} m ({} %), RPE {} m / {} deg, end-to-start {} m\n",
                   num("ate_rmse_m", "{:.3f}"), num("trajectory_length_m", "{:.0f}"),
                   num("ate_percent_of_length", "{:.3f}"), num("rpe_trans_rmse_m", "{:.3f}"),
                   num("rpe_rot_rmse_deg", "{:.3f}"), num("end_to_start_error_m", "{:.2f}"));
  s += fmt::format("{} loop closures, {} relocalisations, longest loss {:.2f} s, {} snapshots\n",
                   r["loop_closures"].get<int>(), r["relocalisations"].get<int>(),
                   r["longest_lost_s"].get<double>(), r["snapshots"].size());
  for (const auto& l : r["loops"]) {
    s += fmt::format("  loop kf {} -> {}: end-to-start {} m -> {} m\n", l["keyframe"].get<long>(),
                     l["loop_keyframe"].get<long>(), l["end_to_start_before_m"].dump(),
                     l["end_to_start_after_m"].dump());
  }
  s += fmt::format(
      "{:.1f} frames per wall second in the SLAM ({:.1f} per CPU second), {:.1f} through the whole "
      "pipeline "
      "(load {})\n",
      t["slam_frames_per_second"].get<double>(), t["slam_frames_per_cpu_second"].get<double>(),
      t["pipeline_frames_per_second"].get<double>(), t["load_average_end"].get<std::string>());
  return s;
}

}  // namespace skyobs::mission
