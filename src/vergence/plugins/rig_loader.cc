#include "vergence/plugins/rig_loader.h"

#include "vergence/plugins/plugins.h"
#include "vergence/util/atomic_file.h"

namespace vergence::plugins {

io::RigFile ReadRig(const std::string& path, const geometry::RigCheckOptions& check) {
  const std::string text = ReadFile(path);
  if (io::IsVergenceRigText(path, text)) {
    return io::ParseVergenceRig(path, text, check);
  }
  io::RigFile out;
  out.path = path;
  using Read = void(const std::string&, const std::string&, geometry::Rig*, std::string*,
                    std::vector<std::string>*);
  LibraryFunction<Read>("interop", "vergence_interop_read_rig")(path, text, &out.rig, &out.format,
                                                                &out.warnings);
  out.document = io::RigToJson(out.rig);
  geometry::ValidateRig(out.rig, path, check);
  return out;
}

}  // namespace vergence::plugins
