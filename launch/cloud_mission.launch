<?xml version="1.0"?>
<!--
  The cloud mission in rviz: the mission over LCM (one process per node), the
  ROS bridge listening to it, rviz with launch/cloud.rviz. Or a recorded log.lcm instead
  of the mission: log:=DIR/log.lcm, replayed by lcm-logplayer (player:=lcm-logplayer, as
  live LCM traffic, the hardware-in-the-loop way) or read by the bridge itself
  (player:=bridge, deterministic).

  roslaunch starts executables of ROS packages only: the build makes <build>/ros/skyobs
  one, so put it on the package path first:
    export ROS_PACKAGE_PATH=$PWD/build/ros:$ROS_PACKAGE_PATH
    roslaunch launch/cloud_mission.launch                      # the mission, live
    roslaunch launch/cloud_mission.launch realtime:=1          # live, at the wall clock's pace
    roslaunch launch/cloud_mission.launch log:=$PWD/out/log.lcm speed:=2
    roslaunch launch/cloud_mission.launch live:=1 lcm_url:=URL   # a live station's run
  live:=1 starts no mission: the bridge listens to a live station (skyobs station, live, on
  the same LCM URL) and its vehicles, at wall pace; the vehicles it holds stale are greyed.
  Topics: /tf (world -> uav_i), /clock (sim time; /use_sim_time is set), /skyobs/markers,
  /skyobs/gp_octomap, /skyobs/uav_i/{path,plan,gp_slice}; the GP octree is saved as
  OUT/gp_map.ot (octovis OUT/gp_map.ot).
-->
<launch>
  <arg name="config" default="$(dirname)/missions/cloud.yaml" doc="mission file (live)"/>
  <arg name="out" default="/tmp/skyobs_cloud" doc="output folder of the live mission and of gp_map.ot"/>
  <arg name="lcm_url" default="udpm://239.255.76.67:7681?ttl=0" doc="LCM URL of the mission (ttl=0: this host)"/>
  <arg name="realtime" default="off" doc="live mission pace: FACTOR x wall time (1: real time), off: as fast as possible"/>
  <arg name="log" default="" doc="a recorded log.lcm to play instead of running the mission"/>
  <arg name="live" default="0" doc="1: show a live station's run on lcm_url instead of running the mission"/>
  <arg name="player" default="lcm-logplayer" doc="who reads log: lcm-logplayer | bridge"/>
  <arg name="speed" default="1" doc="log playback speed (0 with player:=bridge: at once)"/>
  <arg name="log_dir" default="$(eval arg('log').rsplit('/', 1)[0] if '/' in arg('log') else '.')"
       doc="where the log's mission.yaml is read and its gp_map.ot written; default: beside it"/>
  <arg name="mission" default="$(arg log_dir)/mission.yaml" doc="the log's mission (box, fleet)"/>
  <arg name="delay" default="2" doc="[s] the mission or the player starts this long after the bridge"/>
  <arg name="rviz" default="true"/>

  <param name="/use_sim_time" value="true"/>
  <!-- Started late, so that the bridge is already subscribed (it is a passive listener). -->
  <arg name="late" value="sh -c 'sleep $(arg delay); exec &quot;$0&quot; &quot;$@&quot;'"/>

  <group if="$(eval arg('log') == '' and str(arg('live')) == '1')">
    <node pkg="skyobs" type="skyobs" name="bridge" output="screen"
          args="bridge_ros --lcm-url $(arg lcm_url) --live-station --config $(arg config) --out $(arg out)"/>
  </group>

  <group if="$(eval arg('log') == '' and str(arg('live')) != '1')">
    <node pkg="skyobs" type="skyobs" name="bridge" output="screen"
          args="bridge_ros --lcm-url $(arg lcm_url) --config $(arg config) --out $(arg out)"/>
    <node pkg="skyobs" type="skyobs" name="mission" output="screen" launch-prefix="$(arg late)"
          args="cloud --transport lcm --lcm-url $(arg lcm_url) --config $(arg config) --out $(arg out) --realtime $(arg realtime) --no-figures"/>
  </group>

  <group if="$(eval arg('log') != '' and arg('player') == 'lcm-logplayer')">
    <node pkg="skyobs" type="skyobs" name="bridge" output="screen"
          args="bridge_ros --lcm-url $(arg lcm_url) --config $(arg mission) --out $(arg log_dir)"/>
    <node pkg="skyobs" type="lcm_logplayer" name="player" output="screen" launch-prefix="$(arg late)"
          args="-s $(arg speed) -l $(arg lcm_url) $(arg log)"/>
  </group>

  <group if="$(eval arg('log') != '' and arg('player') == 'bridge')">
    <node pkg="skyobs" type="skyobs" name="bridge" output="screen"
          args="bridge_ros --log $(arg log) --speed $(arg speed) --config $(arg mission) --out $(arg log_dir)"/>
  </group>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(dirname)/cloud.rviz"/>
</launch>
