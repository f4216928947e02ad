// File output (atomic for regular files, in place for devices and FIFOs), bounded reads of
// regular files, SHA-256 (FIPS 180-4), the program's identity and the data folder.
#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "io/text.hpp"
#include "soilpen/io/io.hpp"

namespace soilpen {

namespace fs = std::filesystem;
using namespace io_detail;

namespace {

/// True when a process with this id exists (kill(pid, 0) succeeds, or fails only for want
/// of permission).
bool process_alive(long pid) {
  if (pid <= 0) return false;
  return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM;
}

/// Removes the temporaries `<target>.tmp.<pid>` left beside `target` by a writer that was
/// killed: those whose process no longer exists (a live one may be writing).
void remove_stale_temporaries(const fs::path& target) {
  const fs::path folder = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  const std::string prefix = target.filename().string() + ".tmp.";
  std::error_code ec;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string digits = name.substr(prefix.size());
    if (digits.size() > 9 ||
        !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
      continue;
    const long pid = std::stol(digits);
    if (pid == static_cast<long>(::getpid()) || process_alive(pid)) continue;
    std::error_code ignored;
    if (fs::is_regular_file(it->symlink_status(ignored))) fs::remove(it->path(), ignored);
  }
}

}  // namespace

fs::path resolve_links(const fs::path& path) {
  fs::path p = path;
  for (int hops = 0; hops < 40; ++hops) {
    std::error_code ec;
    if (!fs::is_symlink(fs::symlink_status(p, ec))) return p;
    const fs::path next = fs::read_symlink(p, ec);
    if (ec) return p;
    p = next.is_absolute() ? next : p.parent_path() / next;
  }
  throw InputError(path.string(), 0, "", "a file, not a loop of symbolic links");
}

namespace {

/// N when `path` is, or is a chain of links through, one of this process's descriptors
/// (/dev/stdout -> /proc/self/fd/1, /dev/fd/N, /proc/<own pid>/fd/N).
std::optional<int> descriptor_of(const fs::path& path) {
  const std::string own = "/proc/" + std::to_string(static_cast<long>(::getpid())) + "/fd/";
  fs::path p = path;
  std::error_code ec;
  for (int hops = 0; hops <= 40; ++hops) {
    const std::string s = p.lexically_normal().string();
    for (const std::string& prefix :
         {std::string("/proc/self/fd/"), std::string("/dev/fd/"), own}) {
      if (s.rfind(prefix, 0) != 0) continue;
      const std::string digits = s.substr(prefix.size());
      int fd = -1;
      const auto [end, err] = std::from_chars(digits.data(), digits.data() + digits.size(), fd);
      if (err == std::errc{} && end == digits.data() + digits.size() && fd >= 0) return fd;
    }
    if (!fs::is_symlink(fs::symlink_status(p, ec))) break;
    const fs::path next = fs::read_symlink(p, ec);
    if (ec) break;
    p = next.is_absolute() ? next : p.parent_path() / next;
  }
  return std::nullopt;
}

}  // namespace

bool written_in_place(const fs::path& path) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);  // through the links, as open() does
  if (fs::exists(status) && !fs::is_regular_file(status) && !fs::is_directory(status)) return true;
  // A descriptor is the output whatever file it has open: replacing that file by name would
  // leave the descriptor on the old one.
  return descriptor_of(path).has_value();
}

void write_file_atomically(const fs::path& path, const std::string& contents) {
  if (const std::optional<int> fd = descriptor_of(path)) {
    // The same open file as the descriptor (its offset, its O_APPEND), after what the
    // standard streams hold for it.
    std::cout.flush();
    std::cerr.flush();
    std::size_t done = 0;
    while (done < contents.size()) {
      const ssize_t n = ::write(*fd, contents.data() + done, contents.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) throw InputError(path.string(), 0, "", "a writable file");
      done += static_cast<std::size_t>(n);
    }
    return;
  }
  if (written_in_place(path)) {
    // A device (/dev/null, a terminal), a FIFO or a socket: a stream, not a file to replace.
    std::ofstream out(path, std::ios::binary);
    if (out) out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    out.flush();
    if (!out) throw InputError(path.string(), 0, "", "a writable file");
    return;
  }
  const fs::path target = resolve_links(path);
  std::error_code ec;
  remove_stale_temporaries(target);
  const fs::path temporary =
      fs::path(target.string() + ".tmp." + std::to_string(static_cast<long>(::getpid())));
  const auto fail = [&]() {
    std::error_code ignored;
    fs::remove(temporary, ignored);
    throw InputError(path.string(), 0, "", "a writable file");
  };
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) fail();
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    out.flush();
    out.close();
    if (out.fail()) fail();
  }
  fs::rename(temporary, target, ec);
  if (ec) fail();
}

bool same_file(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  const bool same = fs::equivalent(a, b, ec);
  return !ec && same;
}

namespace {

class Sha256 {
 public:
  void update(std::string_view bytes) {
    for (const char c : bytes) {
      block_[fill_++] = static_cast<std::uint8_t>(c);
      if (fill_ == 64) {
        compress();
        fill_ = 0;
      }
    }
    length_ += bytes.size();
  }

  std::string hex_digest() {
    const std::uint64_t bits = length_ * 8;
    block_[fill_++] = 0x80;
    if (fill_ > 56) {
      while (fill_ < 64) block_[fill_++] = 0;
      compress();
      fill_ = 0;
    }
    while (fill_ < 56) block_[fill_++] = 0;
    for (int i = 7; i >= 0; --i) block_[fill_++] = static_cast<std::uint8_t>(bits >> (8 * i));
    compress();
    fill_ = 0;
    std::string hex;
    hex.reserve(64);
    for (const std::uint32_t word : state_) hex += fmt::format("{:08x}", word);
    return hex;
  }

 private:
  static std::uint32_t rotr(std::uint32_t x, int n) { return (x >> n) | (x << (32 - n)); }

  void compress() {
    static constexpr std::array<std::uint32_t, 64> k = {
        0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4,
        0xab1c5ed5, 0xd807aa98, 0x12835b01, 0x243185be, 0x550c7dc3, 0x72be5d74, 0x80deb1fe,
        0x9bdc06a7, 0xc19bf174, 0xe49b69c1, 0xefbe4786, 0x0fc19dc6, 0x240ca1cc, 0x2de92c6f,
        0x4a7484aa, 0x5cb0a9dc, 0x76f988da, 0x983e5152, 0xa831c66d, 0xb00327c8, 0xbf597fc7,
        0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967, 0x27b70a85, 0x2e1b2138, 0x4d2c6dfc,
        0x53380d13, 0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85, 0xa2bfe8a1, 0xa81a664b,
        0xc24b8b70, 0xc76c51a3, 0xd192e819, 0xd6990624, 0xf40e3585, 0x106aa070, 0x19a4c116,
        0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a, 0x5b9cca4f, 0x682e6ff3,
        0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7,
        0xc67178f2};
    std::array<std::uint32_t, 64> w{};
    for (std::size_t t = 0; t < 16; ++t) {
      w[t] = (std::uint32_t{block_[4 * t]} << 24) | (std::uint32_t{block_[4 * t + 1]} << 16) |
             (std::uint32_t{block_[4 * t + 2]} << 8) | std::uint32_t{block_[4 * t + 3]};
    }
    for (std::size_t t = 16; t < 64; ++t) {
      const std::uint32_t s0 = rotr(w[t - 15], 7) ^ rotr(w[t - 15], 18) ^ (w[t - 15] >> 3);
      const std::uint32_t s1 = rotr(w[t - 2], 17) ^ rotr(w[t - 2], 19) ^ (w[t - 2] >> 10);
      w[t] = w[t - 16] + s0 + w[t - 7] + s1;
    }
    std::uint32_t a = state_[0], b = state_[1], c = state_[2], d = state_[3];
    std::uint32_t e = state_[4], f = state_[5], g = state_[6], h = state_[7];
    for (std::size_t t = 0; t < 64; ++t) {
      const std::uint32_t sum1 = rotr(e, 6) ^ rotr(e, 11) ^ rotr(e, 25);
      const std::uint32_t choose = (e & f) ^ (~e & g);
      const std::uint32_t t1 = h + sum1 + choose + k[t] + w[t];
      const std::uint32_t sum0 = rotr(a, 2) ^ rotr(a, 13) ^ rotr(a, 22);
      const std::uint32_t majority = (a & b) ^ (a & c) ^ (b & c);
      const std::uint32_t t2 = sum0 + majority;
      h = g;
      g = f;
      f = e;
      e = d + t1;
      d = c;
      c = b;
      b = a;
      a = t1 + t2;
    }
    state_[0] += a;
    state_[1] += b;
    state_[2] += c;
    state_[3] += d;
    state_[4] += e;
    state_[5] += f;
    state_[6] += g;
    state_[7] += h;
  }

  std::array<std::uint32_t, 8> state_ = {0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a,
                                         0x510e527f, 0x9b05688c, 0x1f83d9ab, 0x5be0cd19};
  std::array<std::uint8_t, 64> block_{};
  std::size_t fill_ = 0;
  std::uint64_t length_ = 0;  ///< bytes hashed so far
};

}  // namespace

std::string sha256_hex(std::string_view bytes) {
  Sha256 hash;
  hash.update(bytes);
  return hash.hex_digest();
}

std::string sha256_file(const fs::path& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw InputError(path.string(), 0, "", "a file, not a folder");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), 0, "", "a readable file");
  Sha256 hash;
  std::array<char, 1 << 16> buffer{};
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    hash.update(std::string_view(buffer.data(), static_cast<std::size_t>(in.gcount())));
  }
  if (in.bad()) throw InputError(path.string(), 0, "", "a readable file");
  return hash.hex_digest();
}

std::optional<std::string> read_regular_file(const fs::path& path, std::uintmax_t max_bytes) {
  const std::string name = path.string();
  struct stat st {};
  if (::lstat(name.c_str(), &st) != 0) {
    if (errno == ENOENT || errno == ENOTDIR) return std::nullopt;  // nothing there
    throw InputError(name, 0, "", "a readable regular file");
  }
  if (S_ISLNK(st.st_mode)) throw InputError(name, 0, "", "a regular file, not a symbolic link");
  const int fd = ::open(name.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw InputError(name, 0, "", "a readable regular file");
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode))
    throw InputError(name, 0, "",
                     "a regular file (not a FIFO, device, socket, folder or link to one)");
  if (static_cast<std::uintmax_t>(st.st_size) > max_bytes)
    throw InputError(name, 0, "",
                     fmt::format("a file of at most {} bytes, got {}", max_bytes, st.st_size));
  // Read at most max_bytes + 1: a file that grows after fstat is still caught by the bound.
  std::string bytes;
  std::array<char, 1 << 16> buffer{};
  for (;;) {
    const ssize_t n = ::read(fd, buffer.data(), buffer.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      throw InputError(name, 0, "", "a readable regular file");
    }
    if (n == 0) break;
    bytes.append(buffer.data(), static_cast<std::size_t>(n));
    if (bytes.size() > max_bytes)
      throw InputError(name, 0, "", fmt::format("a file of at most {} bytes", max_bytes));
  }
  return bytes;
}

std::string program_identity() {
  struct stat st {};
  if (::stat("/proc/self/exe", &st) != 0) return "";
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return "";
  return exe.string() + " " + std::to_string(st.st_size) + " " + std::to_string(st.st_mtim.tv_sec) +
         "." + std::to_string(st.st_mtim.tv_nsec);
}

fs::path default_data_dir() {
  const char* env = std::getenv("SOILPEN_DATA_DIR");
  if (env != nullptr && *env != '\0') return fs::path(env);
  return fs::path(SOILPEN_SOURCE_DIR "/data");
}

}  // namespace soilpen
