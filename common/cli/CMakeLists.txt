# Library sail::cli: the command line of every sailsim executable on CLI11 (Debian libcli11-dev,
# header-only): --help, --version, usage errors (exit 2), deprecated spellings
# (sail/common/cli.h, docs/command_line.md). A component of its own so that sail::common does
# not need CLI11.
sail_add_library(NAME cli SOURCES src/cli.cpp PUBLIC_DEPS sail::common CLI11::CLI11
  NO_FORMER_INCLUDE_PATHS)
