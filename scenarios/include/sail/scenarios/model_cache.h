#pragma once
/// \file model_cache.h
/// The model cache of scenarios that give model.sail (docs/scenarios.md, docs/reliability.md).

#include <string>

#include "sail/scenarios/scenario_config.h"

namespace sail {

/// Returns the modal model file for \p config: model.file as is, or model.sail exported
/// in-process (sail::fem_export) into config.cacheDir as "<sail stem>-<key>.h5". The key hashes
/// the sail file's content (its canonical YAML: comments and layout do not count), the export
/// options and the model-format / FEM version numbers
/// (kModalModelSchemaVersion, kFemModelVersion). An exclusive lock per entry serialises
/// concurrent runs (one exports, the others wait and reuse it); an entry that does not read back
/// is reported on stderr and exported again. Throws sail::InputError for a bad sail file,
/// sail::IoError "model export of <file> into the cache failed: <reason>" otherwise.
std::string prepareModelFile(const ScenarioConfig& config);

/// Throws sail::InputError "<scenario>: key 'model.sail' = '<as given>' (in <scenario>,
/// relative to its folder <dir>): no such file: <absolute resolved path>" (or "is a folder")
/// unless the model path of \p config names a regular file. prepareModelFile calls it first.
void checkModelPath(const ScenarioConfig& config);

/// The version numbers that the cache key covers: a model written under other versions is
/// never reused.
struct ModelVersions {
  int schema;  ///< kModalModelSchemaVersion (the file contract)
  int fem;     ///< kFemModelVersion (what the built-in FEM computes)
};
/// The versions of this build.
ModelVersions currentModelVersions();

/// The cache key of \p config (16 hex digits) under \p versions, for tests and messages.
std::string modelCacheKey(const ScenarioConfig& config, const ModelVersions& versions);
/// The same under currentModelVersions().
std::string modelCacheKey(const ScenarioConfig& config);

/// "modes N, select S".
std::string describeExportOptions(const ScenarioConfig& config);

}  // namespace sail
