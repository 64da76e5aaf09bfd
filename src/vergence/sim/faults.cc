#include "vergence/sim/faults.h"

#include <cmath>

#include "vergence/geometry/perturb.h"
#include "vergence/util/error.h"
#include "vergence/util/grid.h"
#include "vergence/util/suggest.h"

namespace vergence::sim {

std::string ToString(Fault::Kind kind) {
  switch (kind) {
    case Fault::Kind::kMove:
      return "move";
    case Fault::Kind::kDrop:
      return "drop";
    case Fault::Kind::kLose:
      return "lose";
    case Fault::Kind::kSpike:
      return "spike";
  }
  return "?";
}

Fault ParseFault(const std::string& spec) {
  const std::string what = Param("fault") + " '" + spec + "'";
  const std::string form = ": expected move@T:SPEC, drop@T+D[:P], lose@T+D:CAM or spike@T+D:EXTRA";
  const size_t at = spec.find('@');
  Require(at != std::string::npos && at > 0, what + form);
  Fault f;
  f.spec = spec;
  const std::string kind = spec.substr(0, at);
  if (kind == "move") {
    f.kind = Fault::Kind::kMove;
  } else if (kind == "drop") {
    f.kind = Fault::Kind::kDrop;
  } else if (kind == "lose") {
    f.kind = Fault::Kind::kLose;
  } else if (kind == "spike") {
    f.kind = Fault::Kind::kSpike;
  } else {
    throw InputError(what + ": unknown kind '" + kind + "'" + form +
                     util::DidYouMean(kind, {"move", "drop", "lose", "spike"}));
  }
  const std::string rest = spec.substr(at + 1);
  const size_t colon = rest.find(':');
  const std::string when = rest.substr(0, colon);
  const std::string args = colon == std::string::npos ? "" : rest.substr(colon + 1);
  const size_t plus = when.find('+');
  f.t = ParseDouble(when.substr(0, plus), what + " time");
  Require(f.t >= 0, what + ": the time must be >= 0 s");
  if (plus != std::string::npos) {
    f.duration = ParseDouble(when.substr(plus + 1), what + " duration");
    Require(f.duration > 0, what + ": the duration must be > 0 s");
  }
  switch (f.kind) {
    case Fault::Kind::kMove:
      Require(plus == std::string::npos, what + ": a move happens at one time (no +D)");
      Require(!args.empty(), what + ": needs the perturbation, e.g. move@2:1.y=0.03,1.yaw=3");
      f.perturbation = args;
      break;
    case Fault::Kind::kDrop:
      Require(plus != std::string::npos, what + ": needs a duration, e.g. drop@2+0.5");
      if (!args.empty()) {
        f.probability = ParseDouble(args, what + " probability");
        Require(f.probability > 0 && f.probability <= 1, what + ": P must be in (0, 1]");
      }
      break;
    case Fault::Kind::kLose:
      Require(plus != std::string::npos && !args.empty(),
              what + ": needs a duration and a camera, e.g. lose@2+0.5:1");
      f.camera = args;
      break;
    case Fault::Kind::kSpike:
      Require(plus != std::string::npos && !args.empty(),
              what + ": needs a duration and the extra latency, e.g. spike@2+0.5:0.1");
      f.extra_s = ParseDouble(args, what + " extra latency");
      Require(f.extra_s > 0, what + ": the extra latency must be > 0 s");
      break;
  }
  return f;
}

}  // namespace vergence::sim
