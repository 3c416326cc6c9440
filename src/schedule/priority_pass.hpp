#pragma once
// A quick prioritized pass over the passing orders, for networks where CPSM's zone-by-zone
// orders wait on each other in a cycle (internal to the scheduler). The robots are timed one at a
// time, the most critical first (the paper's least total float; robots that must pass first
// where another starts or ends in their way, before that other). Each robot moves at full speed
// along its path against the robots already timed, whose times stay fixed; at every zone with one
// of them it passes first where it can clear the zone before the other gets there (the gaps
// between critical robots are used), and otherwise waits for the other. A "first" that a later
// wait breaks is turned into "second" and the robot is timed again. Every order so chosen is met
// by the times of the pass, so the orders form no cycle, and the pass is linear in the network
// for all but the robots it retimes (O(nodes + order edges) in all, bounded restarts per robot).
// This is the fixed-path form of prioritized planning (Erdmann & Lozano-Perez 1987).
#include <cpsm/schedule/network.hpp>

#include <optional>
#include <vector>

namespace cpsm::detail {

struct PriorityPassInput {
  const TimingNetwork& network;
  const ConflictZones& zones;
  const std::vector<double>& robot_float;  ///< per robot: the paper's total float
  const std::vector<char>& forced;      ///< per zone: only one order is possible
  const std::vector<char>& forced_i_first;
  bool slices = true;                   ///< the continuous-time constraints
  double safe_time = 0.0;               ///< ST between the crossing points' passes, >= 0
  /// When it fires the pass gives up (none): it runs beside the float rule's solve, which
  /// stops on it too.
  const Termination* termination = nullptr;
};

struct PriorityPassResult {
  std::vector<char> i_first;  ///< per zone: robot i passes first
  /// Per node: the pass's times, which meet every order exactly. For robots at constant speed
  /// they are the network's earliest times for these orders (TimingNetwork::adopt).
  std::vector<double> t;
};

/// The orders, or none when forced orders contradict each other or the termination fired.
/// `storage`: an array whose memory the result's times may take (none: fresh).
std::optional<PriorityPassResult> priority_pass(const PriorityPassInput& in, std::vector<double> storage = {});

}  // namespace cpsm::detail
