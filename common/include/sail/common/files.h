#pragma once
/// \file files.h
/// Reading a whole file, and publishing one so that no reader ever sees half of it: the one
/// place of the project that does either (every tool and library uses these).
///
/// Publication: the bytes go to a temporary name in the same folder ("<path>.tmp-<pid>-<n>"),
/// which is fsynced, renamed over \p path, and the folder is fsynced, so that after a crash
/// either the old file or the whole new one is there. On any failure (full disk, no
/// permission, a signal) the temporary is removed, IoError is thrown and \p path is left as
/// it was. IoError is the project's one file-error type (sail/common/errors.h).

#include <string>
#include <vector>

namespace sail {

/// The whole content of \p path (bytes, unchanged). Throws IoError "<path>: cannot read:
/// <reason>" when it cannot be opened or read, or is a folder.
std::string readText(const std::string& path);

/// Publishes \p bytes as \p path (see the file comment). Throws IoError "<path>: cannot write
/// <what>: <stage>: <reason, e.g. No space left on device>" (\p what e.g. "modal model").
void writeFileAtomically(const std::string& path, const std::string& bytes,
                         const std::string& what = "");
void writeFileAtomically(const std::string& path, const std::vector<char>& bytes,
                         const std::string& what = "");
void writeFileAtomically(const std::string& path, const std::vector<unsigned char>& bytes,
                         const std::string& what = "");

/// A fresh temporary name beside \p path for a file another writer (HDF5, a child process,
/// a stream) fills before publishFile: "<dir>/.<leaf>.tmp-<pid>-<n>", hidden, unique in this
/// process. Nothing is created.
std::string temporaryPathFor(const std::string& path);

/// Publishes the finished temporary \p tmp as \p path: fsync \p tmp, rename it to \p path,
/// fsync the folder. On failure removes \p tmp and throws IoError; \p path is untouched.
/// Works for a folder \p tmp as well (a run folder, frames rendered into a temporary folder):
/// an existing \p path folder is exchanged with it in one step (RENAME_EXCHANGE) and then
/// removed, so that \p path is the old or the new folder, never a mixture.
void publishFile(const std::string& tmp, const std::string& path, const std::string& what = "");

/// Removes \p path (a file or a whole folder) if it is there; never throws.
void removeQuietly(const std::string& path) noexcept;

}  // namespace sail
