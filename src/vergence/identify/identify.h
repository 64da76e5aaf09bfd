// The loop identified from a recorded run (method, "The loop identified from a recorded run").
//
// From the frames of a run (time stamps, the command issued at each frame, the measured robot
// point) it estimates the sampling period T (median frame interval), the transport delay d from
// image to motion (the command of frame n acts from t_n + d, a continuous parameter: the hold
// of each command is shifted by d, not rounded to samples), the effective gain g (point speed
// per commanded speed) and the robot's response to its integrated set point s = ∫ g u(t - d):
//   delay          p = s
//   first-order    τ p' = s - p                        (a lag without velocity feedforward)
//   second-order   p'' = wn² (s - p) + 2 ζ wn (s' - p')  (the set point's speed fed forward)
// (or their digital form at the inner servo's rate, `servo_rate`), by simulating the model on the
// recorded commands (zero-order hold, delayed) and matching the measured points (simulation error,
// Levenberg–Marquardt on the whole run, started from a 1-D search of the delay and a grid of
// responses). σ of each parameter is from the Jacobian at the optimum and the residual variance: s²
// (JᵀJ)⁻¹, s² = RSS / (3 M − k) over M measured frames and k parameters (white measurement noise
// assumed). A richer model is warranted when its AIC (3 M ln(RSS / 3 M) + 2 k) is below the delay
// model's and its response parameters are identifiable. A response parameter that the run does not
// pin (σ above half its value, or the fit at the edge of its range) is reported as not
// identifiable, with the reason, and no value. The loop's gain bounds are stability/discrete.h's
// ComputeGainBounds at the identified period and delay for M = g I (exact calibration, the
// identified gain) with the chosen model's response as the sampled model's robot (SampledRobot:
// stability/sampled_plant.h, the same models at the same inner-servo rate).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "vergence/identify/loop_log.h"
#include "vergence/stability/discrete.h"

namespace vergence::identify {

enum class RobotModel { kDelay, kFirstOrder, kSecondOrder };
const char* ToString(RobotModel m);                   // "delay", "first-order", "second-order"
RobotModel ParseRobotModel(const std::string& text);  // throws InputError (Param "model")

struct IdentifyOptions {
  RobotModel model = RobotModel::kDelay;
  double period = 0;              // s; 0: the median frame interval
  double period_tolerance = 0.1;  // largest relative deviation of a frame interval from T
  double max_delay = 0.5;         // s: the delay searched in [0, max_delay]
  int min_frames = 20;            // measured frames at least
  // The robot's inner servo rate (Hz; 0: a continuous response). A digital inner servo reads
  // the latest command at each of its ticks (t_0 + k / servo_rate) and sets the velocity held
  // over the tick: delay v = u; first-order v = (s - p) / τ; second-order
  // v += dt [wn² (s - p) + 2 ζ wn (u - v)]; the set point s advances by u dt (sim/robot.h).
  double servo_rate = 0;
  void Check() const;  // throws InputError
};

// One estimated parameter: value and σ, or not identifiable (value and std NaN) with why.
struct Estimate {
  double value = NAN, std = NAN;
  bool identifiable = true;
  std::string reason;
};

// The parameters of a model's response (those of other models are unused).
struct ResponseParameters {
  double delay = 0, gain = 1;
  double time_constant = 0.01;                      // first-order, s
  double natural_frequency = 5;                     // second-order, Hz
  double damping = 1;                               // second-order
  Eigen::Vector3d start = Eigen::Vector3d::Zero();  // the point at rest before the first command
  double servo_rate = 0;                            // Hz, not fitted: IdentifyOptions::servo_rate
};

struct ModelFit {
  RobotModel model = RobotModel::kDelay;
  ResponseParameters parameters;
  Estimate delay, gain, time_constant, natural_frequency, damping;
  int parameter_count = 0;
  double residual_rms = NAN;  // m, per coordinate, over the measured frames
  double aic = NAN;
  int iterations = 0;
  std::vector<Eigen::Vector3d> predicted;  // at every frame of the log
};

struct LoopIdentification {
  double period = 0;          // s
  bool period_given = false;  // options.period, not the median
  double period_spread = 0;   // largest |dt - T| / T over the frame intervals
  int frames = 0, measured_frames = 0;
  ModelFit delay_fit;  // the delay model, always
  ModelFit fit;        // the model asked for (the delay model itself for kDelay)
  // The fit's response parameters identifiable and its AIC below delay_fit's (false for kDelay).
  bool richer_warranted = false;
  // Period and latency d (whole samples and fraction) of the model chosen: fit where the
  // richer model is warranted, delay_fit otherwise.
  stability::SampledOptions timing;
  stability::GainBounds bounds;  // at `timing`, M = g I
};

// Throws InputError (naming the log's file and line) for too few frames, a varying period,
// commands that are all zero, or a measured point that does not follow the commands.
LoopIdentification IdentifyLoop(const LoopLog& log, const IdentifyOptions& options);

// The robot of the sampled model (stability/sampled_plant.h) for an identified model: its
// response with τ (first-order) or wn, ζ (second-order), at the inner servo's rate `servo_rate`
// (0: continuous); the delay model is the point moving with its command.
stability::RobotPlant SampledRobot(RobotModel model, double time_constant, double natural_frequency,
                                   double damping, double servo_rate);

// The model's predicted point at each frame time of `log` (exact integration between the
// frame times and the delayed command changes).
std::vector<Eigen::Vector3d> SimulateResponse(const LoopLog& log, RobotModel model,
                                              const ResponseParameters& p);

}  // namespace vergence::identify
