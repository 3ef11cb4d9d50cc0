#include "tangible/core/file_io.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <vector>

namespace tangible {

namespace {

Error os_error(const std::string& path, const std::string& what) {
  return Error{path, {}, what + ": " + std::strerror(errno)};
}

class FdWriter final : public FileWriter {
 public:
  explicit FdWriter(int fd) : fd_(fd) { buffer_.reserve(kBufferSize); }

  void write(const void* data, std::size_t size) override {
    if (failed_) return;
    const auto* bytes = static_cast<const char*>(data);
    if (size >= kBufferSize) {
      flush();
      write_all(bytes, size);
      return;
    }
    if (buffer_.size() + size > kBufferSize) flush();
    buffer_.insert(buffer_.end(), bytes, bytes + size);
  }

  bool flush() {
    if (!buffer_.empty()) write_all(buffer_.data(), buffer_.size());
    buffer_.clear();
    return !failed_;
  }
  bool failed() const { return failed_; }
  int saved_errno() const { return saved_errno_; }

 private:
  static constexpr std::size_t kBufferSize = 1 << 20;

  void write_all(const char* data, std::size_t size) {
    while (size > 0 && !failed_) {
      const ssize_t n = ::write(fd_, data, size);
      if (n < 0) {
        if (errno == EINTR) continue;
        failed_ = true;
        saved_errno_ = errno;
        return;
      }
      data += n;
      size -= static_cast<std::size_t>(n);
    }
  }

  int fd_;
  std::vector<char> buffer_;
  bool failed_ = false;
  int saved_errno_ = 0;
};

}  // namespace

Expected<MappedFile> MappedFile::open(const std::string& path, bool populate) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return os_error(path, "cannot open");
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    Error e = os_error(path, "cannot stat");
    ::close(fd);
    return e;
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    return Error{path, {}, "not a regular file"};
  }
  MappedFile file;
  file.path_ = path;
  file.size_ = static_cast<std::size_t>(st.st_size);
  if (file.size_ > 0) {
    void* p = ::mmap(nullptr, file.size_, PROT_READ, MAP_PRIVATE | (populate ? MAP_POPULATE : 0), fd, 0);
    if (p == MAP_FAILED) {
      Error e = os_error(path, "cannot map");
      ::close(fd);
      return e;
    }
    // Two separate pieces of advice (they are values, not bits): read ahead, and soon.
    ::madvise(p, file.size_, MADV_SEQUENTIAL);
    ::madvise(p, file.size_, MADV_WILLNEED);
    file.data_ = static_cast<const std::byte*>(p);
  }
  ::close(fd);
  return file;
}

MappedFile::MappedFile(MappedFile&& other) noexcept
    : path_(std::move(other.path_)), data_(other.data_), size_(other.size_) {
  other.data_ = nullptr;
  other.size_ = 0;
}

MappedFile& MappedFile::operator=(MappedFile&& other) noexcept {
  if (this != &other) {
    if (data_ != nullptr) ::munmap(const_cast<std::byte*>(data_), size_);
    path_ = std::move(other.path_);
    data_ = other.data_;
    size_ = other.size_;
    other.data_ = nullptr;
    other.size_ = 0;
  }
  return *this;
}

MappedFile::~MappedFile() {
  if (data_ != nullptr) ::munmap(const_cast<std::byte*>(data_), size_);
}

Status write_file_atomic(const std::string& path, const std::function<Status(FileWriter&)>& produce) {
  const std::string temp = path + ".tmp-" + std::to_string(::getpid());
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return os_error(temp, "cannot create");
  FdWriter writer(fd);
  Status produced = produce(writer);
  const bool flushed = writer.flush();
  const int write_errno = writer.saved_errno();
  const bool synced = flushed && ::fsync(fd) == 0;
  const bool closed = ::close(fd) == 0;
  if (!produced || !flushed || !synced || !closed) {
    ::unlink(temp.c_str());
    if (!produced) return produced;
    errno = write_errno != 0 ? write_errno : errno;
    return os_error(path, "cannot write");
  }
  if (::rename(temp.c_str(), path.c_str()) != 0) {
    Error e = os_error(path, "cannot rename temporary file into place");
    ::unlink(temp.c_str());
    return e;
  }
  return {};
}

Expected<std::size_t> file_size(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return os_error(path, "cannot stat");
  return static_cast<std::size_t>(st.st_size);
}

}  // namespace tangible
