// vergence.loop/1: the loop identified from a recorded run (docs/formats.md, schema
// docs/schemas/loop.schema.json), written by `vergence identify-loop` and read back by analyses
// that take the identified timing.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "vergence/identify/identify.h"

namespace vergence::identify {

// The document for an identification of `log`.
nlohmann::json LoopJson(const LoopLog& log, const IdentifyOptions& options,
                        const LoopIdentification& id);

// What an analysis takes from a vergence.loop/1 document: the model chosen (the fit asked for
// where the richer model is warranted, the delay model's fit otherwise) and its parameters.
struct IdentifiedLoop {
  double period = 0;              // s
  double delay = 0;               // s (image to motion)
  double gain = 1;                // effective gain
  double servo_rate = 0;          // Hz, the inner servo rate the fit modelled (0: continuous)
  bool richer_warranted = false;  // a first- or second-order fit asked for and warranted
  RobotModel model = RobotModel::kDelay;
  double time_constant = NAN;      // s, first-order and identifiable
  double natural_frequency = NAN;  // Hz, second-order and identifiable
  double damping = NAN;            // second-order and identifiable
};

// Parses and checks a vergence.loop/1 document (`source` names it in errors): the format, a
// period > 0, a delay >= 0, a gain > 0, the response parameters where identifiable; a richer fit
// that is not warranted gives the delay model's (`delay_fit`). Throws InputError naming the
// field.
IdentifiedLoop ParseLoopJson(const std::string& text, const std::string& source);
IdentifiedLoop ReadLoopJson(const std::string& path);

}  // namespace vergence::identify
