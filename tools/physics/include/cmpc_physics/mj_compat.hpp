// The few MuJoCo calls whose API changed after Debian 12's 2.2.2 (../shared notes, section 6):
// loading a model from a string (mj_makeEmptyFileVFS was removed in 3.2; mj_addBufferVFS replaces
// it) and a warning handler that keeps the engine from writing MUJOCO_LOG.TXT into the current
// directory. Everything else the plant uses is the same in 2.2.2 and 3.x.
#pragma once
#include <cstring>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>

#include <mujoco/mujoco.h>

namespace cmpc::physics {

// MuJoCo's warnings are counted in mjData::warning and checked after every step by the plant; the
// text is not needed (the default handler prints it and appends it to MUJOCO_LOG.TXT).
inline void quiet_mujoco_warnings() {
  mju_user_warning = [](const char*) {};
}

// The MJCF parser and compiler are not documented as thread-safe in 2.2.2: the margin sweeps load
// their models on several threads, so loading is serialised (it is short; stepping is not).
inline mjModel* load_model_from_string(const std::string& xml) {
  static std::mutex parser;
  const std::lock_guard<std::mutex> lock(parser);
  auto vfs = std::make_unique<mjVFS>();  // large struct: off the stack
  mj_defaultVFS(vfs.get());
  char err[1000] = "";
#if mjVERSION_HEADER >= 320
  if (mj_addBufferVFS(vfs.get(), "model.xml", xml.data(), static_cast<int>(xml.size())) != 0)
    throw std::runtime_error("MuJoCo: cannot hold the model in its virtual file system");
#else
  if (mj_makeEmptyFileVFS(vfs.get(), "model.xml", static_cast<int>(xml.size())) != 0)
    throw std::runtime_error("MuJoCo: cannot hold the model in its virtual file system");
  std::memcpy(vfs->filedata[mj_findFileVFS(vfs.get(), "model.xml")], xml.data(), xml.size());
#endif
  mjModel* m = mj_loadXML("model.xml", vfs.get(), err, sizeof err);
  mj_deleteVFS(vfs.get());
  if (!m) throw std::runtime_error(std::string("MuJoCo refused the model: ") + err);
  return m;
}

}  // namespace cmpc::physics
