// Faults injected into a servo run: `KIND@TIME[+DURATION][:ARGS]`, TIME and DURATION in
// seconds of simulated time.
//
//   move@T:SPEC       the true rig changes at T by the perturbation SPEC of
//                     geometry/perturb.h ("1.y=0.03,1.yaw=3": camera 1 moved 3 cm along
//                     its own y and turned 3 degrees); the controller keeps its estimate.
//   drop@T+D[:P]      frames captured in [T, T+D) are lost, each with probability P
//                     (default 1); the controller has nothing new and commands a stop.
//   lose@T+D:CAM      the robot's feature is lost in camera CAM (1, 2 or its name) for
//                     [T, T+D): in image mode its disk is hidden from that camera and the
//                     tracker has to reacquire it; in fast mode the measurement is missing.
//   spike@T+D:EXTRA   commands from frames captured in [T, T+D) arrive EXTRA s later.
// The run keeps going; ServoSummary::faults says what each one did.
#pragma once

#include <string>
#include <vector>

namespace vergence::sim {

struct Fault {
  enum class Kind { kMove, kDrop, kLose, kSpike };
  Kind kind = Kind::kMove;
  double t = 0, duration = 0;
  std::string perturbation;  // move
  double probability = 1;    // drop
  std::string camera;        // lose: "1", "2" or a camera name
  double extra_s = 0;        // spike
  std::string spec;          // as given

  bool Active(double time) const { return time >= t && time < t + duration; }
};

// Parses one fault; throws InputError naming the spec and what was expected.
Fault ParseFault(const std::string& spec);

std::string ToString(Fault::Kind kind);

}  // namespace vergence::sim
