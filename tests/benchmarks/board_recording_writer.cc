// Writes a simulated board recording of the calibration of whole recordings
// (testing/board_recording.h) as the files `vergence calibrate --board` reads, for
// scripts/bench_large_calibration.sh:
//
//   bench_board_recording POSES CAMERAS DIR
//
// DIR/log.csv (the robot poses, vergence.motions/1), DIR/points.csv (idx,cam,point_id,u,v),
// DIR/board.json, DIR/truth.json (the true rig) and DIR/init.json (the true rig's poses turned
// by 1° and moved by 1 cm, its focal lengths 2 % off and its principal points 5 px off: the
// start of a calibration with intrinsics). Prints the counts as one JSON line.
#include <cstdio>
#include <filesystem>
#include <string>

#include "testing/board_recording.h"
#include "vergence/board/board_json.h"
#include "vergence/calibration/simulate.h"
#include "vergence/io/rig_json.h"
#include "vergence/util/atomic_file.h"
#include "vergence/util/error.h"

int main(int argc, char** argv) {
  using namespace vergence;
  if (argc != 4) {
    std::fprintf(stderr, "usage: bench_board_recording POSES CAMERAS DIR\n");
    return 2;
  }
  try {
    const int poses = std::stoi(argv[1]), cameras = std::stoi(argv[2]);
    const std::filesystem::path dir(argv[3]);
    std::filesystem::create_directories(dir);
    const testing::BoardRecording rec = testing::SimulateBoardRecording(poses, cameras, 0.3, 1);
    WriteFileAtomic((dir / "log.csv").string(), io::MotionsToCsv(rec.log));
    WriteFileAtomic((dir / "points.csv").string(), testing::PointObservationsCsv(rec.observations));
    WriteFileAtomic((dir / "board.json").string(), board::BoardToJsonText(rec.board));
    io::WriteRig((dir / "truth.json").string(), rec.truth);
    geometry::Rig init = calibration::PerturbRigRandomly(rec.truth, 1.0, 0.01, 17);
    for (geometry::Camera& c : init.cameras) {
      c.K(0, 0) *= 1.02;
      c.K(1, 1) *= 0.98;
      c.K(0, 2) += 5;
      c.K(1, 2) -= 5;
    }
    io::WriteRig((dir / "init.json").string(), init);
    std::printf("{\"poses\": %d, \"cameras\": %d, \"observations\": %zu}\n", poses, cameras,
                rec.observations.size());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_board_recording: %s\n", e.what());
    return 2;
  }
  return 0;
}
