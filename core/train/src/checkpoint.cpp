#include <onsac/train/checkpoint.hpp>

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>

namespace onsac::train {
namespace fs = std::filesystem;

namespace {

constexpr char kMagic[8] = {'O', 'N', 'S', 'A', 'C', 'C', 'K', 'P'};

std::uint64_t fnv1a(std::span<const std::byte> data, std::uint64_t h = 0xcbf29ce484222325ull) {
  for (std::byte b : data) {
    h ^= static_cast<std::uint8_t>(b);
    h *= 0x100000001b3ull;
  }
  return h;
}

template <class T>
void append(std::vector<std::byte>& out, const T& v) {
  const auto* p = reinterpret_cast<const std::byte*>(&v);
  out.insert(out.end(), p, p + sizeof(T));
}

std::string sys_error(const std::string& what, const fs::path& file) {
  return what + " " + file.string() + ": " + std::strerror(errno);
}

void write_all(int fd, const std::byte* data, std::size_t n, const fs::path& file) {
  while (n > 0) {
    const ssize_t w = ::write(fd, data, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      throw CheckpointError(sys_error("cannot write", file) +
                            (err == ENOSPC  ? " (the disk is full)"
                             : err == EFBIG ? " (the file size limit is reached: ulimit -f)"
                                            : ""));
    }
    data += w;
    n -= static_cast<std::size_t>(w);
  }
}

}  // namespace

void write_file_atomically(const fs::path& file, std::span<const std::byte> bytes) {
  const fs::path tmp = file.string() + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw CheckpointError(sys_error("cannot create", tmp));
  try {
    write_all(fd, bytes.data(), bytes.size(), tmp);
    if (::fsync(fd) != 0) throw CheckpointError(sys_error("cannot fsync", tmp));
  } catch (...) {
    ::close(fd);
    ::unlink(tmp.c_str());
    throw;
  }
  if (::close(fd) != 0) {
    ::unlink(tmp.c_str());
    throw CheckpointError(sys_error("cannot close", tmp));
  }
  if (::rename(tmp.c_str(), file.c_str()) != 0) {
    const std::string msg = sys_error("cannot rename " + tmp.string() + " to", file);
    ::unlink(tmp.c_str());
    throw CheckpointError(msg);
  }
  const fs::path dir = file.has_parent_path() ? file.parent_path() : fs::path(".");
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);  // best effort: makes the rename durable
    ::close(dfd);
  }
}

void write_file_atomically(const fs::path& file, const std::string& text) {
  write_file_atomically(file, std::as_bytes(std::span<const char>(text.data(), text.size())));
}

void Checkpoint::put(const std::string& name, std::span<const std::byte> bytes) {
  sections_[name].assign(bytes.begin(), bytes.end());
}

std::span<const std::byte> Checkpoint::get(const std::string& name) const {
  const auto it = sections_.find(name);
  if (it == sections_.end()) throw CheckpointError("checkpoint has no section '" + name + "'");
  return it->second;
}

std::vector<std::string> Checkpoint::names() const {
  std::vector<std::string> out;
  for (const auto& [k, v] : sections_) out.push_back(k);
  return out;
}

void Checkpoint::write(const fs::path& file) const {
  std::vector<std::byte> out;
  std::size_t total = 24;
  for (const auto& [k, v] : sections_) total += 12 + k.size() + v.size();
  out.reserve(total);
  out.insert(out.end(), reinterpret_cast<const std::byte*>(kMagic),
             reinterpret_cast<const std::byte*>(kMagic) + 8);
  append(out, kFormatVersion);
  append(out, static_cast<std::uint32_t>(sections_.size()));
  for (const auto& [k, v] : sections_) {
    append(out, static_cast<std::uint32_t>(k.size()));
    out.insert(out.end(), reinterpret_cast<const std::byte*>(k.data()),
               reinterpret_cast<const std::byte*>(k.data()) + k.size());
    append(out, static_cast<std::uint64_t>(v.size()));
    out.insert(out.end(), v.begin(), v.end());
  }
  append(out, fnv1a(out));
  write_file_atomically(file, out);
}

Checkpoint Checkpoint::read(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in)
    throw CheckpointError("cannot open checkpoint " + file.string() + ": " + std::strerror(errno));
  in.seekg(0, std::ios::end);
  const auto file_size = static_cast<std::size_t>(in.tellg());
  in.seekg(0, std::ios::beg);
  std::vector<std::byte> data(file_size);
  in.read(reinterpret_cast<char*>(data.data()), static_cast<std::streamsize>(file_size));
  if (!in) throw CheckpointError("cannot read checkpoint " + file.string());
  const auto corrupt = [&](const std::string& why) {
    return CheckpointError("checkpoint " + file.string() + " is unusable: " + why);
  };
  if (data.size() < 24 || std::memcmp(data.data(), kMagic, 8) != 0)
    throw corrupt("not an onsac checkpoint");
  std::uint64_t stored;
  std::memcpy(&stored, data.data() + data.size() - 8, 8);
  if (fnv1a(std::span<const std::byte>(data.data(), data.size() - 8)) != stored)
    throw corrupt("checksum mismatch (truncated or damaged file)");
  std::size_t pos = 8;
  const auto take = [&](void* dst, std::size_t n) {
    if (pos + n > data.size() - 8) throw corrupt("truncated section table");
    std::memcpy(dst, data.data() + pos, n);
    pos += n;
  };
  std::uint32_t version, count;
  take(&version, 4);
  if (version != kFormatVersion)
    throw corrupt("format version " + std::to_string(version) + ", this onsac reads version " +
                  std::to_string(kFormatVersion));
  take(&count, 4);
  Checkpoint c;
  for (std::uint32_t i = 0; i < count; ++i) {
    std::uint32_t name_len;
    take(&name_len, 4);
    std::string name(name_len, '\0');
    take(name.data(), name_len);
    std::uint64_t len;
    take(&len, 8);
    if (pos + len > data.size() - 8) throw corrupt("truncated section '" + name + "'");
    c.sections_[name].assign(data.begin() + static_cast<std::ptrdiff_t>(pos),
                             data.begin() + static_cast<std::ptrdiff_t>(pos + len));
    pos += len;
  }
  return c;
}

}  // namespace onsac::train
