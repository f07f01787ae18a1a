// Checkpoint files: a set of named binary sections written atomically.
//
// Layout (little-endian): "ONSACCKP" magic, u32 format version, u32 section count, then per section
// u32 name length, name bytes, u64 payload length, payload bytes; finally a u64 FNV-1a checksum of
// everything before it. write() goes to "<file>.tmp", fsyncs it, renames it over <file> and fsyncs
// the directory, so a crash leaves either the old or the new checkpoint, never a torn one. Errors
// (full disk, permissions) throw CheckpointError naming the file and the system's reason, and leave
// the previous checkpoint untouched.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <map>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace onsac::train {

class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Checkpoint {
 public:
  static constexpr std::uint32_t kFormatVersion = 1;

  // Raw bytes of a section (replaces an existing one). Values and arrays are stored as their
  // object representation: give types without padding, or checkpoints stop comparing bitwise.
  void put(const std::string& name, std::span<const std::byte> bytes);
  template <class T>
  requires std::is_trivially_copyable_v<T>
  void put_value(const std::string& name, const T& value) {
    put(name, std::as_bytes(std::span<const T, 1>(&value, 1)));
  }
  template <class T>
  requires std::is_trivially_copyable_v<T>
  void put_array(const std::string& name, std::span<const T> values) {
    put(name, std::as_bytes(values));
  }

  bool has(const std::string& name) const { return sections_.count(name) != 0; }
  // Throws CheckpointError when the section is missing.
  std::span<const std::byte> get(const std::string& name) const;
  template <class T>
  requires std::is_trivially_copyable_v<T> T get_value(const std::string& name)
  const {
    const auto b = get(name);
    if (b.size() != sizeof(T))
      throw CheckpointError("checkpoint section '" + name + "' has " + std::to_string(b.size()) +
                            " bytes, expected " + std::to_string(sizeof(T)));
    T v;
    std::memcpy(&v, b.data(), sizeof(T));
    return v;
  }
  // Copies a section into `out`, which must have exactly the stored size.
  template <class T>
  requires std::is_trivially_copyable_v<T>
  void get_array(const std::string& name, std::span<T> out) const {
    const auto b = get(name);
    if (b.size() != out.size_bytes())
      throw CheckpointError("checkpoint section '" + name + "' has " + std::to_string(b.size()) +
                            " bytes, expected " + std::to_string(out.size_bytes()));
    std::memcpy(out.data(), b.data(), b.size());
  }
  std::vector<std::string> names() const;

  // Atomic write (see above).
  void write(const std::filesystem::path& file) const;
  // Reads and verifies magic, version and checksum.
  static Checkpoint read(const std::filesystem::path& file);

 private:
  std::map<std::string, std::vector<std::byte>> sections_;
};

// Writes `text` to `file` atomically (temporary file, fsync, rename, fsync of the directory).
void write_file_atomically(const std::filesystem::path& file, std::span<const std::byte> bytes);
void write_file_atomically(const std::filesystem::path& file, const std::string& text);

}  // namespace onsac::train
