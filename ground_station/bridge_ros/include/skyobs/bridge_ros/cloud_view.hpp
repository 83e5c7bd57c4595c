// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Path.h>
#include <octomap/ColorOcTree.h>
#include <sensor_msgs/PointCloud2.h>
#include <visualization_msgs/MarkerArray.h>

#include <skyobs/aircraft_state_t.hpp>
#include <skyobs/control_plan_t.hpp>
#include <skyobs/gp_model_t.hpp>
#include <skyobs/mission_status_t.hpp>
#include <skyobs/wind_sample_t.hpp>

#include "skyobs/bridge_ros/gp_map_view.hpp"
#include "skyobs/firmware/aircraft_model.hpp"

namespace skyobs::bridge_ros {

/// What the operator's view shows and how often it changes (sim time).
struct CloudViewConfig {
  int num_uavs = 3;                       ///< [-] fleet size: UAV ids 0..num_uavs-1
  GpMapViewConfig map;                    ///< box, voxels, slices
  std::string world_frame = "world";      ///< ENU (REP-103)
  std::string uav_frame_prefix = "uav_";  ///< body frame (FLU) of UAV i: prefix + i
  double path_period_s = 1.0;             ///< [s] spacing of the executed-path poses
  double marker_period_s = 0.5;           ///< [s] the marker array is refreshed this often
  double slice_resample_dz = 10.0;        ///< [m] a UAV's slice is redone when it climbs this much
  double rollout_step_s = 0.25;           ///< [s] spacing of the planned-path poses
  int max_wind_arrows = 600;              ///< [-] most recent wind samples drawn
  double wind_arrow_scale = 10.0;         ///< [s] arrow length per m/s of wind
  double uav_model_scale = 20.0;          ///< [-] UAV models drawn this many times life size
  double utility_min = 0.0;               ///< [-] U_tot drawn red
  double utility_max = 1.0;               ///< [-] U_tot drawn green
  /// Show flight<i>/truth when present (a simulated mission); false: the vehicles' own
  /// states only (a live station's run, where a simulated world's truth is not the view's).
  bool show_truth = true;

  /// @throws std::invalid_argument naming the field, its value and what was expected.
  void validate() const;
};

/// What one input changed: the outputs a publisher should send now.
struct ViewUpdate {
  std::vector<geometry_msgs::TransformStamped> transforms;  ///< world -> uav_i
  std::vector<int> executed_paths;  ///< UAVs whose executed path gained a pose
  std::vector<int> planned_paths;   ///< UAVs with a new plan
  std::vector<int> slices;          ///< UAVs whose GP slice was recomputed
  bool markers = false;             ///< the marker array is due
  bool octree = false;              ///< a new GP octree was built
  std::optional<ros::Time> clock;   ///< sim time advanced to this
};

/// The ground-station operator's view of a cloud mission, transport-free: it
/// is fed the decoded flows of the mission (any order within a flow's time order; a
/// recorded log is in time order) and keeps the ROS messages that show it:
///  - tf world -> uav_i from the states, with the attitude the aircraft model implies
///    (firmware::AircraftModel::attitude_of: roll from the commanded turn);
///  - nav_msgs/Path of each UAV's executed trajectory (one pose per path_period_s) and of
///    its current plan, rolled out with firmware::AircraftModel::propagate, slice by slice,
///    in the GP's mean wind at the start of each slice (the wind the planner assumed,
///    thesis 1.3), from the UAV's last state at or before the plan's start, itself
///    propagated to the start with the command it was flying;
///  - a MarkerArray: the mission box, a glider model per UAV (with a sphere at its centre,
///    visible when the flat model is seen edge-on, and its name), the latest wind samples as
///    arrows (coloured by w), the plans coloured by utility U_tot (eq. 1.10);
///  - a PointCloud2 slice of the GP map at each UAV's altitude (fields w, w_std);
///  - an OctoMap ColorOcTree of the GP map over the box (GpMapView).
///
/// States: flight<i>/truth (10 Hz, the simulator's truth) is used when it is present,
/// firmware<i>/state (1 Hz, the on-board estimate, all a real ground station receives)
/// otherwise. All stamps are sim time (utime), which the bridge also publishes on /clock.
class CloudView {
 public:
  /// @throws std::invalid_argument if `config` is invalid.
  explicit CloudView(const CloudViewConfig& config);

  /// A state of UAV state.uav_id; `truth` for flight<i>/truth.
  /// @throws std::invalid_argument on a uav_id outside [0, num_uavs).
  ViewUpdate on_state(const aircraft_state_t& state, bool truth);
  /// @throws std::invalid_argument on a uav_id outside [0, num_uavs).
  ViewUpdate on_wind_sample(const wind_sample_t& sample);
  /// @throws std::invalid_argument on bad hyperparameters.
  ViewUpdate on_gp_model(const gp_model_t& model);
  /// @throws std::invalid_argument on a uav_id outside [0, num_uavs) or a malformed plan.
  ViewUpdate on_plan(const control_plan_t& plan);

  /// A live station's status (live/status): which vehicles it holds stale, named in its
  /// message ("stale: firmware1 firmware2"); they are drawn grey until a status says
  /// otherwise. Moves the clock.
  ViewUpdate on_status(const mission_status_t& status);
  /// True if the last status held UAV `uav` stale.
  bool stale(int uav) const { return uavs_.at(static_cast<std::size_t>(uav)).stale; }

  /// Decodes one LCM datagram of the mission (channel names of the cloud mission:
  /// flight<i>/truth, firmware<i>/state, firmware<i>/wind_sample, mapper/gp_model,
  /// planner/plan<i>, and a live station's live/status; trailing bytes, DSAAM's header or a
  /// link signature, are ignored) and feeds it. Other
  /// channels (flight<i>/sensors, firmware<i>/actuators, DSAAM's own) are ignored.
  /// @return nullopt for an ignored channel.
  /// @throws std::invalid_argument if a known channel's data does not decode.
  std::optional<ViewUpdate> feed(const std::string& channel, const std::uint8_t* data,
                                 std::size_t size);
  /// The channels feed shows for this view's UAVs (exact names): a live tap needs to
  /// receive these only.
  std::vector<std::string> channels() const;

  const nav_msgs::Path& executed_path(int uav) const { return uavs_.at(uav).executed; }
  const nav_msgs::Path& planned_path(int uav) const { return uavs_.at(uav).planned; }
  const sensor_msgs::PointCloud2& slice(int uav) const { return uavs_.at(uav).slice; }
  /// The whole marker array (box, UAVs, wind arrows, plans), stamped with the sim time.
  visualization_msgs::MarkerArray markers() const;
  /// The latest octree (null before the first GP model) and its marker array.
  const octomap::ColorOcTree* octree() const { return octree_.get(); }
  const visualization_msgs::MarkerArray& octree_markers() const { return octree_markers_; }

  std::string uav_frame(int uav) const;
  const CloudViewConfig& config() const { return config_; }
  const GpMapView& map() const { return map_; }
  std::int64_t utime() const { return utime_; }

 private:
  struct Uav {
    std::deque<aircraft_state_t> history;  // recent states, for the plan roll-outs
    std::optional<aircraft_state_t> latest;
    bool has_truth = false;
    nav_msgs::Path executed, planned;
    std::int64_t last_path_utime = 0;
    bool has_path_pose = false;
    std::optional<double> plan_utility;
    sensor_msgs::PointCloud2 slice;
    std::optional<double> slice_altitude;
    bool stale = false;
  };
  Uav& at(int uav_id, const char* where);
  void advance(std::int64_t utime, ViewUpdate& update);
  geometry_msgs::Pose pose_of(const firmware::AircraftState& x,
                              const firmware::AircraftCommand& u) const;
  void resample(int uav, double altitude, ViewUpdate& update);
  void roll_out(int uav, const control_plan_t& plan);

  CloudViewConfig config_;
  GpMapView map_;
  firmware::AircraftModel model_;
  std::vector<Uav> uavs_;
  std::deque<wind_sample_t> samples_;
  std::int64_t wind_sample_count_ = 0;
  std::int64_t utime_ = 0;
  std::optional<std::int64_t> last_marker_utime_;
  std::unique_ptr<octomap::ColorOcTree> octree_;
  visualization_msgs::MarkerArray octree_markers_;
};

/// ros::Time of a sim time [us] (>= 0).
ros::Time stamp_of(std::int64_t utime);

}  // namespace skyobs::bridge_ros
