#pragma once
/// \file checksum.hpp
/// The two helpers of Stride's append-only checkpoint files (basin runs, structure searches):
/// a 64-bit FNV-1a hash of text (run identities, per-line checksums) and the exact text of a
/// double (C99 hexadecimal floating point, "%a"), so that a value read back is bit-identical.

#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

namespace stride::analysis {

/// 64-bit FNV-1a of `text`.
inline std::uint64_t fnv1a(std::string_view text) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const char c : text) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;
  }
  return h;
}

/// `v` as C99 hexadecimal floating point (exact; strtod reads it back bit for bit).
inline std::string hex_double(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%a", v);
  return buf;
}

}  // namespace stride::analysis
