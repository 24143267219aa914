// Files that survive a crash whole or not at all, and their checksums: what
// a checkpoint is made of (coupler/README.md, "Checkpoints and resume").
//
// A file is written under a temporary name, flushed to the disk, renamed
// over its final name and its directory flushed (POSIX rename is atomic):
// after a kill or a power cut either the previous file or the complete new
// one is there, never a torn one. A full disk shows as an error naming the
// file and the system's reason ("No space left on device"), and leaves the
// previous file as it was.
#pragma once

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace fdcosim::common {

/// A file could not be written, flushed, renamed or read; what() names the
/// file and the system's reason.
class DurableFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The temporary name a file is written under before commit_file: the final
/// name with ".partial" appended (never read as a finished file).
std::filesystem::path partial_path(const std::filesystem::path& final_path);

/// Flushes `partial` to the disk (fsync), renames it to `final_path` and
/// flushes the directory. Throws DurableFileError; `partial` is then removed
/// and `final_path` is untouched.
void commit_file(const std::filesystem::path& partial, const std::filesystem::path& final_path);

/// Writes `text` to `final_path` atomically (partial_path, then commit_file).
void write_file_atomically(const std::filesystem::path& final_path, const std::string& text);

/// Copies `from` to `to` atomically (to a partial name, then commit_file).
void copy_file_atomically(const std::filesystem::path& from, const std::filesystem::path& to);

/// Flushes a directory's entries (after creating or renaming files in it).
void sync_directory(const std::filesystem::path& directory);

/// The CRC-32 (zlib's, the polynomial of gzip and PNG) of a whole file.
/// Throws DurableFileError if it cannot be read.
std::uint32_t file_crc32(const std::filesystem::path& path);

}  // namespace fdcosim::common
