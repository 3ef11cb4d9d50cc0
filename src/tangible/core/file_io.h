// Whole-file reading by memory map, and crash-safe writing (temporary file, fsync, rename).
// Every file tangible writes goes through write_file_atomic, so a killed run leaves no half file.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <span>
#include <string>

#include "tangible/core/expected.h"

namespace tangible {

// A read-only view of a file's bytes. Memory-mapped; empty files give an empty span.
// Moving is cheap; the mapping lives as long as the object.
class MappedFile {
 public:
  // populate: fault every page in now, in one call (for a caller that reads all of it at
  // once, as the cache loader does); otherwise pages come in as they are read.
  static Expected<MappedFile> open(const std::string& path, bool populate = false);

  std::span<const std::byte> bytes() const { return {data_, size_}; }
  const std::string& path() const { return path_; }

  MappedFile(MappedFile&& other) noexcept;
  MappedFile& operator=(MappedFile&& other) noexcept;
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  ~MappedFile();

 private:
  MappedFile() = default;
  std::string path_;
  const std::byte* data_ = nullptr;
  std::size_t size_ = 0;
};

// Sequential writer handed to the callback of write_file_atomic. Buffered; errors are sticky.
class FileWriter {
 public:
  virtual ~FileWriter() = default;
  virtual void write(const void* data, std::size_t size) = 0;
  void write(std::span<const std::byte> bytes) { write(bytes.data(), bytes.size()); }
  void write(const std::string& text) { write(text.data(), text.size()); }
};

// Writes PATH by calling `produce` on a writer to "PATH.tmp-PID", flushing it to disk and
// renaming it over PATH. On any error (or if `produce` returns an error) the temporary is
// removed and PATH is untouched.
Status write_file_atomic(const std::string& path, const std::function<Status(FileWriter&)>& produce);

// File size, or an error naming the path.
Expected<std::size_t> file_size(const std::string& path);

}  // namespace tangible
