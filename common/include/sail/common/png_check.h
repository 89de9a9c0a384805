#pragma once
/// \file png_check.h
/// Is a PNG file complete? A cheap structural check of what another program (gnuplot) wrote:
/// the signature, an IHDR first, every chunk whole with a correct CRC-32, and IEND last with
/// nothing after it. A PNG cut short by a full disk, or with bytes changed, fails it.

#include <string>

namespace sail {

/// "" when \p path is a complete PNG file, else the reason ("cannot open: ...", "not a PNG
/// file (no signature)", "truncated in chunk 'IDAT' at byte 65536 of 65536", "CRC mismatch in
/// chunk 'IDAT' at byte 33", "no IEND chunk", ...).
std::string checkPngFile(const std::string& path);

}  // namespace sail
