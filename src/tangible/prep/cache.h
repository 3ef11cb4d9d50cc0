// The .tgc cache: the whole preprocessed HapticModel in one versioned binary file that loads
// by memory-mapping (no parsing, no copy), or into memory of its own on huge pages when asked
// (CacheMemory). Layout and validation rules in cache.cpp.
#pragma once

#include <cstddef>
#include <span>
#include <string>

#include "tangible/core/expected.h"
#include "tangible/prep/haptic_model.h"

namespace tangible {

// 2: the two-level grid (sub-cell offsets); 3: checksums of 1 MiB blocks; 4: face
// neighbours; 5: surface cells; 6: holes filled; 7: the report by field name; 8: no
// surface cells.
inline constexpr std::uint32_t kCacheVersion = 8;

// Written to a temporary file and renamed, so an interrupted write never leaves a cache that
// looks valid.
Status save_cache(const std::string& path, const HapticModel& model);

// Where a loaded cache's arrays live. kMapped: the file's pages (page cache, 4 KiB pages, shared
// with other processes, nothing copied). kHugePages: a copy in anonymous memory advised for
// transparent huge pages (Linux, THP "madvise" or "always"): one TLB entry then covers 2 MiB
// instead of 4 KiB, so a cold load into a gigabyte of mesh does not also miss the TLB; costs
// the copy and memory of its own. The program maps (why: docs/experiments/2026-12-huge-pages.md).
enum class CacheMemory { kMapped, kHugePages };

// Maps the file (and, for kHugePages, copies it into memory of its own) and checks magic,
// version, sizes, checksums and every index against its range; a corrupt, truncated or
// old-version cache is refused with a message saying so.
Expected<HapticModel> load_cache(const std::string& path, CacheMemory memory = CacheMemory::kMapped);

// The same checks on a cache already in memory (tests, fuzzers, a cache read from elsewhere).
// The bytes are copied into a buffer the model owns (64-byte aligned, as the file's sections
// are, on huge pages where the kernel gives them), so the caller may free them on return.
// `path` only names the source in errors.
Expected<HapticModel> parse_cache(std::span<const std::byte> bytes, const std::string& path);

// True when the file starts with the cache magic.
bool is_cache_file(const std::string& path);

// The checksum the cache's sections carry, for files written beside a cache.
std::uint64_t cache_checksum(std::span<const std::byte> bytes);

}  // namespace tangible
