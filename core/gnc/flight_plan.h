#pragma once
// Flight-plan executor of the built-in "simple controller" (the stand-in for flight software of
// HeliCAT, seed section 2.2.4): a list of segments executed in order, with mode logic, touchdown
// detection and Flight-56-style fault protection (seed section 4.2).
//
// Each controller tick k (time t = k dt, integer ticks only) StepFlightPlan reads the estimated
// state and produces a Reference (gnc_types.h): N-E position/velocity/acceleration, AGL height and
// vertical speed, heading and yaw rate, the mode, and whether the control loops are closed.
//
// Segments (SegmentType):
//   kTakeoff  spin up on the ground for spin_up_time (rotor_speed_fraction ramps 0 -> 1, loops
//             open), then climb at vertical_rate to height_agl, holding the N-E position and
//             heading captured at the start of the segment.
//   kClimbTo  move to height_agl (up or down) at vertical_rate.
//   kHover    hold the current reference for duration.
//   kGoto     fly the straight line from the current reference to (north, east) at ground_speed
//             with a jerk-limited speed profile (half-sine acceleration ramps of peak
//             horizontal_acceleration, flight_plan.cc SpeedProfile), moving
//             the height reference to height_agl at vertical_rate at the same time.
//   kYawTo    turn to heading at yaw_rate (shortest way).
//   kDescend  descend at vertical_rate for duration (no altitude target).
//   kLand     descend at vertical_rate (landing_rate when 0) until touchdown is detected, then
//             spin down for spin_down_time and disarm. Later segments (a further take-off) follow.
// Vertical references follow the same speed profile (speed vertical_rate, peak acceleration
// vertical_acceleration) from the reference height at the segment start to the target, with the
// profile speed as feed-forward; open-ended descents (kDescend, kLand, land-now) reach their rate
// by the same half-sine acceleration ramp and then descend at constant speed. The heading ramps linearly at the yaw rate. A segment is complete when its reference
// has arrived and the estimate is within the tolerances (altitude_tolerance, position_tolerance,
// yaw_tolerance); hover/descend complete on time. When the last segment is not kLand the executor
// keeps holding the final reference (mode kHover).
//
// Touchdown detection (seed 4.2, Flight 59): in kLanding/kEmergencyLanding, touchdown is declared
// when [contact flag] or [height_agl < touchdown_arm_height and |vertical_speed_up| <
// touchdown_speed_threshold] holds continuously for touchdown_persistence.
//
// Fault protection (seed 4.2, Flight 56), checked in the airborne modes kClimb..kDescend:
//   kHeightAboveAltimeterRange  height_agl > max_height_agl (altimeter valid range)
//   kTiltExceeded               tilt of the estimated attitude > max_tilt
//   kEnergyBudgetExceeded       energy_used > energy_budget
// A condition that persists for fault_persistence is recorded (reason, tick, time, value, limit;
// each reason once, also while landing now) and the first one switches to "land now": hold the estimated N-E position and heading at the
// fault, descend at landing_rate from the estimated height, touchdown detection, spin-down,
// disarm; the remaining segments are skipped.
//
// Throws std::invalid_argument from ValidateOrThrow/ResetFlightPlan for an invalid model.

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/gnc/gnc_types.h"

namespace rotorsweep::gnc {

enum class SegmentType : std::int32_t {
  kTakeoff = 0,
  kClimbTo = 1,
  kHover = 2,
  kGoto = 3,
  kYawTo = 4,
  kDescend = 5,
  kLand = 6,
};
const char* ToString(SegmentType type);

struct Segment {
  SegmentType type = SegmentType::kHover;
  double height_agl = 0.0;     // target height above ground, positive up (kTakeoff, kClimbTo, kGoto) [m]
  double vertical_rate = 0.0;  // magnitude of the vertical speed; 0 = model default [m/s]
  double duration = 0.0;       // kHover, kDescend [s]
  double north = 0.0;          // kGoto waypoint North [m]
  double east = 0.0;           // kGoto waypoint East [m]
  double ground_speed = 0.0;   // kGoto cruise speed, > 0 [m/s]
  double heading = 0.0;        // kYawTo target heading, from North towards East [rad]
  double yaw_rate = 0.0;       // kYawTo turn rate magnitude; 0 = model default [rad/s]
};

enum class FaultReason : std::int32_t {
  kHeightAboveAltimeterRange = 0,
  kTiltExceeded = 1,
  kEnergyBudgetExceeded = 2,
};
inline constexpr int kNumFaultReasons = 3;
const char* ToString(FaultReason reason);

struct FaultRecord {
  FaultReason reason = FaultReason::kHeightAboveAltimeterRange;
  std::int64_t tick = 0;  // tick at which the fault was declared (after persistence)
  double time = 0.0;      // tick * dt [s]
  double value = 0.0;     // measured value that tripped (m, rad or J)
  double limit = 0.0;     // the limit it exceeded
};

struct FlightPlanModel {
  std::vector<Segment> segments;

  double spin_up_time = 3.0;             // rotor spin-up before take-off climb [s]
  double spin_down_time = 3.0;           // rotor spin-down after touchdown [s]
  double default_vertical_rate = 1.0;    // used when a segment's vertical_rate is 0 [m/s]
  double landing_rate = 1.0;             // kLand default and land-now descent rate [m/s]
  double default_yaw_rate = 0.5;         // used when a kYawTo segment's yaw_rate is 0 [rad/s]
  double horizontal_acceleration = 0.5;  // kGoto speed-profile peak acceleration [m/s^2]
  double vertical_acceleration = 0.5;    // vertical speed-profile peak acceleration [m/s^2]

  double altitude_tolerance = 0.2;   // "reached" band on height [m]
  double position_tolerance = 0.5;   // "reached" radius on N-E position [m]
  double yaw_tolerance = 0.05;       // "reached" band on heading [rad]
  double integrator_enable_height = 0.5;  // integrators run only above this height [m]

  double touchdown_arm_height = 1.0;        // touchdown by speed only below this height [m]
  double touchdown_speed_threshold = 0.15;  // |vertical speed| counted as "stopped" [m/s]
  double touchdown_persistence = 0.5;       // condition must hold this long [s]

  bool fault_protection = true;
  double max_height_agl = 30.0;  // altimeter valid range [m]
  double max_tilt = 0.6;         // [rad]
  double energy_budget = std::numeric_limits<double>::infinity();  // [J]
  double fault_persistence = 0.1;  // a fault condition must hold this long [s]

  // Messages naming field, value and rule broken; empty when valid.
  std::vector<std::string> Validate() const;
  void ValidateOrThrow() const;  // std::invalid_argument with all messages
};

struct FlightPlanData {
  int segment_index = -1;             // -1 before the first tick; segments.size() when done
  std::int64_t segment_start_tick = 0;
  double segment_start_time = 0.0;
  std::int64_t mode_start_tick = 0;   // tick the current mode was entered
  FlightMode mode = FlightMode::kPreflight;
  Reference reference;                // the output of the last StepFlightPlan

  // Reference values captured when the segment (or phase) began.
  Eigen::Vector2d start_p_NE = Eigen::Vector2d::Zero();
  double start_height = 0.0;
  double start_yaw = 0.0;
  // kGoto line: unit direction and length from start_p_NE to the waypoint.
  Eigen::Vector2d goto_direction = Eigen::Vector2d::Zero();
  double goto_length = 0.0;

  // Touchdown detection.
  std::int64_t touchdown_candidate_tick = -1;  // first tick of the current run of "stopped"
  bool touchdown_detected = false;
  std::int64_t touchdown_tick = -1;
  double touchdown_time = 0.0;

  // Fault protection.
  std::array<std::int64_t, kNumFaultReasons> fault_candidate_tick{};  // -1 when not pending
  std::array<bool, kNumFaultReasons> fault_recorded{};    // indexed by FaultReason
  std::array<FaultRecord, kNumFaultReasons> faults{};  // in order declared; first num_faults valid
  int num_faults = 0;
  bool land_now = false;
  bool plan_complete = false;  // disarmed after the last segment or after land-now
};

// Start state: kPreflight, reference holding `initial` (position, height, heading). Validates.
void ResetFlightPlan(const FlightPlanModel& model, FlightPlanData& data,
                     const EstimatedState& initial);

// Advance one controller tick (t = tick * dt) and return data.reference. Allocates nothing.
const Reference& StepFlightPlan(const FlightPlanModel& model, FlightPlanData& data,
                                std::int64_t tick, double dt, const EstimatedState& est);

}  // namespace rotorsweep::gnc
