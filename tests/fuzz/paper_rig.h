// The paper rig (data/rigs/paper.json), read once: the rig the spec targets parse against.
#pragma once

#include "fuzz_common.h"
#include "vergence/io/rig_json.h"

namespace vergence::fuzz {

inline const geometry::Rig& PaperRig() {
  static const geometry::Rig rig = io::RigFromJson(
      io::ParseJson(SourceFile("data/rigs/paper.json"), "paper.json"), "paper.json");
  return rig;
}

}  // namespace vergence::fuzz
