#include "fdcosim/common/durable_file.hpp"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <unistd.h>
#include <vector>

#include <zlib.h>

namespace fdcosim::common {
namespace {

[[noreturn]] void fail(const std::string& what, const std::filesystem::path& path, int error) {
  throw DurableFileError("cannot " + what + " " + path.string() + ": " + std::strerror(error));
}

// Flushes a file or directory by path; the descriptor is closed again.
void sync_path(const std::filesystem::path& path, int flags, const char* what) {
  const int fd = ::open(path.c_str(), flags | O_CLOEXEC);
  if (fd < 0) fail(std::string("open (to flush) ") + what, path, errno);
  if (::fsync(fd) != 0) {
    const int error = errno;
    ::close(fd);
    fail(std::string("flush ") + what, path, error);
  }
  if (::close(fd) != 0) fail(std::string("close ") + what, path, errno);
}

void write_all(int fd, const char* data, std::size_t size, const std::filesystem::path& path) {
  while (size > 0) {
    const ssize_t written = ::write(fd, data, size);
    if (written < 0) {
      if (errno == EINTR) continue;
      fail("write", path, errno);
    }
    data += written;
    size -= static_cast<std::size_t>(written);
  }
}

}  // namespace

std::filesystem::path partial_path(const std::filesystem::path& final_path) {
  return final_path.string() + ".partial";
}

void sync_directory(const std::filesystem::path& directory) {
  sync_path(directory.empty() ? std::filesystem::path(".") : directory, O_RDONLY | O_DIRECTORY, "directory");
}

void commit_file(const std::filesystem::path& partial, const std::filesystem::path& final_path) {
  try {
    sync_path(partial, O_RDONLY, "file");
    std::error_code error;
    std::filesystem::rename(partial, final_path, error);
    if (error) fail("rename " + partial.string() + " to", final_path, error.value());
    sync_directory(final_path.parent_path());
  } catch (const DurableFileError&) {
    std::error_code ignored;
    std::filesystem::remove(partial, ignored);
    throw;
  }
}

void write_file_atomically(const std::filesystem::path& final_path, const std::string& text) {
  const std::filesystem::path partial = partial_path(final_path);
  const int fd = ::open(partial.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail("create", partial, errno);
  try {
    write_all(fd, text.data(), text.size(), partial);
  } catch (const DurableFileError&) {
    ::close(fd);
    std::error_code ignored;
    std::filesystem::remove(partial, ignored);
    throw;
  }
  if (::close(fd) != 0) {
    const int error = errno;
    std::error_code ignored;
    std::filesystem::remove(partial, ignored);
    fail("close", partial, error);
  }
  commit_file(partial, final_path);
}

void copy_file_atomically(const std::filesystem::path& from, const std::filesystem::path& to) {
  const std::filesystem::path partial = partial_path(to);
  const int in = ::open(from.c_str(), O_RDONLY | O_CLOEXEC);
  if (in < 0) fail("open", from, errno);
  const int out = ::open(partial.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (out < 0) {
    const int error = errno;
    ::close(in);
    fail("create", partial, error);
  }
  std::vector<char> buffer(1 << 20);
  try {
    while (true) {
      const ssize_t n = ::read(in, buffer.data(), buffer.size());
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) fail("read", from, errno);
      if (n == 0) break;
      write_all(out, buffer.data(), static_cast<std::size_t>(n), partial);
    }
  } catch (const DurableFileError&) {
    ::close(in);
    ::close(out);
    std::error_code ignored;
    std::filesystem::remove(partial, ignored);
    throw;
  }
  ::close(in);
  if (::close(out) != 0) {
    const int error = errno;
    std::error_code ignored;
    std::filesystem::remove(partial, ignored);
    fail("close", partial, error);
  }
  commit_file(partial, to);
}

std::uint32_t file_crc32(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) fail("open", path, errno);
  uLong crc = ::crc32(0L, Z_NULL, 0);
  std::vector<unsigned char> buffer(1 << 20);
  while (true) {
    const ssize_t n = ::read(fd, buffer.data(), buffer.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int error = errno;
      ::close(fd);
      fail("read", path, error);
    }
    if (n == 0) break;
    crc = ::crc32(crc, buffer.data(), static_cast<uInt>(n));
  }
  ::close(fd);
  return static_cast<std::uint32_t>(crc);
}

}  // namespace fdcosim::common
