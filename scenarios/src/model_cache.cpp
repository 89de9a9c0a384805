// The model cache of scenarios with model.sail: the sail description is exported in-process
// with sail::fem (no shell, no exporter binary) into <cache_dir>/<stem>-<key>.h5. The key hashes
// the sail file's text, the export options and the model-format and FEM version numbers. A lock
// per entry makes concurrent runs export once and never read a half-written file; a cached file
// that does not read back (corrupt, truncated) is reported and exported again.
#include "sail/scenarios/model_cache.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "sail/common/errors.h"
#include "sail/common/files.h"
#include "sail/common/yaml_checks.h"
#include "sail/fem_export/fem_modal.h"
#include "sail/fem_export/sail_description.h"
#include "sail/fem_export/sail_fem.h"
#include "sail/modal_model/modal_model.h"
#include "sail/scenarios/run_folder.h"

namespace fs = std::filesystem;

namespace sail {
namespace {

std::uint64_t fnv1a(const std::string& bytes, std::uint64_t h = 1469598103934665603ull) {
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

std::string readSailFile(const std::string& path) {
  if (fs::is_directory(path)) throw sail::InputError(path + ": is a directory, not a sail file");
  if (!fs::exists(path)) throw sail::InputError(path + ": cannot open sail file (no such file)");
  return sail::readText(path);
}

// Blocking exclusive flock on <entry>.lock for the lifetime of the object.
class EntryLock {
 public:
  explicit EntryLock(const std::string& entry) : path_(entry + ".lock") {
    fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw sail::IoError(describeSystemError("cannot open cache lock", path_, errno));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      std::cerr << "model: another run is exporting " << entry << "; waiting for it\n";
      while (::flock(fd_, LOCK_EX) != 0)
        if (errno != EINTR) throw sail::IoError(describeSystemError("cannot lock", path_, errno));
    }
  }
  ~EntryLock() { ::close(fd_); }
  EntryLock(const EntryLock&) = delete;
  EntryLock& operator=(const EntryLock&) = delete;

 private:
  std::string path_;
  int fd_ = -1;
};

ExportOptions exportOptions(const ScenarioConfig& c) {
  ExportOptions o;
  o.modes = c.exportModes;
  switch (c.exportSelect) {
    case ExportSelection::Count:
      o.selection = ModeSelection::Count;
      break;
    case ExportSelection::Participation:
      o.selection = ModeSelection::Participation;
      break;
  }
  o.source_file = c.sailFile;
  o.command_line = "sail_run model cache: " + describeExportOptions(c);
  return o;
}

// True if \p path reads back as a valid model; otherwise says why and removes it.
bool usableCacheEntry(const std::string& path) {
  if (!fs::exists(path)) return false;
  try {
    (void)readModalModel(path);
    return true;
  } catch (const std::exception& e) {
    std::cerr << "model: the cached model " << path << " is unreadable (" << e.what()
              << "); exporting it again\n";
  }
  std::error_code ec;
  fs::remove(path, ec);
  return false;
}

void exportInto(const ScenarioConfig& c, const std::string& out) {
  std::cerr << "model: exporting " << c.sailFile << " (" << describeExportOptions(c) << ") -> "
            << out << '\n';
  try {
    const SailDescription sail = loadSailDescription(c.sailFile);
    const SailFem fem = buildSailFem(sail);
    const SailModalExport ex = exportSailModalModel(
        fem, exportOptions(c), [](const std::string& m) { std::cerr << "  " << m << '\n'; });
    writeModalModel(ModalModel::fromData(ex.data, c.sailFile), out);
  } catch (const std::exception& e) {
    throw sail::IoError("model export of " + c.sailFile + " into the cache failed: " + e.what());
  }
}

}  // namespace

std::string describeExportOptions(const ScenarioConfig& c) {
  return "modes " + std::to_string(c.exportModes) + ", select " +
         exportSelections().name(c.exportSelect);
}

ModelVersions currentModelVersions() { return {kModalModelSchemaVersion, kFemModelVersion}; }

std::string modelCacheKey(const ScenarioConfig& c) {
  return modelCacheKey(c, currentModelVersions());
}

std::string modelCacheKey(const ScenarioConfig& c, const ModelVersions& v) {
  std::ostringstream versions;
  versions << "model-schema " << v.schema << "; fem " << v.fem << "; " << describeExportOptions(c);
  std::ostringstream key;
  key << std::hex << std::setw(16) << std::setfill('0')
      << fnv1a(canonicalYaml(readSailFile(c.sailFile)), fnv1a(versions.str()));
  return key.str();
}

void checkModelPath(const ScenarioConfig& c) {
  const std::string& path = c.modelFile.empty() ? c.sailFile : c.modelFile;
  std::error_code ec;
  if (fs::is_regular_file(path, ec)) return;
  const std::string resolved = fs::absolute(path, ec).lexically_normal().string();
  const std::string what = fs::is_directory(path, ec) ? "is a folder, not a file: "
                           : fs::exists(path, ec)     ? "is not a regular file: "
                                                      : "no such file: ";
  const std::string origin =
      c.modelOrigin.empty() ? (c.modelFile.empty() ? "sail file" : "model file") : c.modelOrigin;
  throw sail::InputError((c.sourceFile.empty() ? "" : c.sourceFile + ": ") + origin + ": " + what +
                         resolved);
}

std::string prepareModelFile(const ScenarioConfig& c) {
  checkModelPath(c);
  if (!c.modelFile.empty()) return c.modelFile;
  const std::string key = modelCacheKey(c);
  std::error_code ec;
  fs::create_directories(c.cacheDir, ec);
  if (ec) throw sail::IoError("cannot create the model cache " + c.cacheDir + ": " + ec.message());
  const std::string out =
      (fs::path(c.cacheDir) / (fs::path(c.sailFile).stem().string() + "-" + key + ".h5")).string();
  EntryLock lock(out);
  if (usableCacheEntry(out)) {
    std::cerr << "model: using cached " << out << " (" << c.sailFile << ", "
              << describeExportOptions(c) << ")\n";
    return out;
  }
  exportInto(c, out);
  return out;
}

}  // namespace sail
