#pragma once
/// \file version.h
/// The version of this build: the project version of CMake's project(VERSION) and the git
/// revision the build was made from (`git describe --always --dirty`, taken at each build, so
/// a new commit or an edited file changes it; "unknown" outside a git checkout). Every
/// executable prints it with --version; a result file can record it.

#include <string>

namespace sail {

/// The project version, e.g. "0.1.0".
std::string projectVersion();

/// The git revision of the build, e.g. "9fead42c1d3e" or "9fead42c1d3e-dirty"; "unknown" when
/// the build was not made from a git checkout.
std::string gitRevision();

/// "<project version> (git <revision>)", e.g. "0.1.0 (git 9fead42c1d3e-dirty)".
std::string versionString();

}  // namespace sail
