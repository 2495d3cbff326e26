#include "laprob/teleop/auth.hpp"

#include <fcntl.h>
#include <sodium.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace laprob::teleop {
namespace {

static_assert(kAuthKeySize == crypto_auth_hmacsha512256_KEYBYTES, "key size");
static_assert(wire::kMacSize == crypto_auth_hmacsha512256_BYTES, "the mac field holds the whole tag");

std::string mode_text(mode_t mode) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "%04o", static_cast<unsigned>(mode & 07777));
  return buf;
}

int hex_digit(std::uint8_t c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

/// Closes a descriptor on every path out.
struct Fd {
  int fd = -1;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

bool ensure_sodium() { return sodium_init() >= 0; }

}  // namespace

AuthKey::~AuthKey() { sodium_memzero(bytes.data(), bytes.size()); }

const char* auth_kind_name(wire::AuthKind kind) {
  switch (kind) {
    case wire::AuthKind::kNone: return "none";
    case wire::AuthKind::kHmacSha512_256: return "hmac-sha512-256";
    case wire::AuthKind::kBlake2b256: return "blake2b-256";
    case wire::AuthKind::kTest: return "test";
  }
  return "unknown";
}

bool parse_auth_kind(const std::string& text, wire::AuthKind& out) {
  if (text == "none") {
    out = wire::AuthKind::kNone;
    return true;
  }
  if (text == "hmac-sha512-256") {
    out = wire::AuthKind::kHmacSha512_256;
    return true;
  }
  return false;
}

HmacSha512_256::HmacSha512_256(const AuthKey& key) : key_(key) {
  if (!ensure_sodium()) throw std::runtime_error("libsodium: sodium_init failed");
}

void HmacSha512_256::sign(const std::uint8_t* message, std::size_t size, std::uint8_t* mac) const {
  crypto_auth_hmacsha512256(mac, message, size, key_.bytes.data());
}

bool HmacSha512_256::verify(const std::uint8_t* message, std::size_t size, const std::uint8_t* mac) const {
  return crypto_auth_hmacsha512256_verify(mac, message, size, key_.bytes.data()) == 0;
}

const char* to_string(KeyFileError e) {
  switch (e) {
    case KeyFileError::kOk: return "ok";
    case KeyFileError::kMissing: return "missing";
    case KeyFileError::kUnreadable: return "unreadable";
    case KeyFileError::kNotRegularFile: return "not a regular file";
    case KeyFileError::kTooOpen: return "accessible by group or others";
    case KeyFileError::kWrongSize: return "wrong size";
    case KeyFileError::kBadHex: return "bad hex";
    case KeyFileError::kExists: return "exists";
    case KeyFileError::kCreateFailed: return "create failed";
  }
  return "unknown";
}

KeyFileError load_key_file(const std::string& path, AuthKey& out, std::string& message) {
  const std::string what = "key file " + path;
  if (path.empty()) {
    message = "key file: no path given";
    return KeyFileError::kMissing;
  }
  Fd f;
  // O_NONBLOCK: opening a FIFO must not wait for a writer (it is refused below anyway).
  f.fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY | O_NONBLOCK);
  if (f.fd < 0) {
    const int err = errno;
    message = what + ": " + std::strerror(err);
    return err == ENOENT || err == ENOTDIR ? KeyFileError::kMissing : KeyFileError::kUnreadable;
  }
  struct stat st {};
  if (::fstat(f.fd, &st) != 0) {
    message = what + ": fstat: " + std::strerror(errno);
    return KeyFileError::kUnreadable;
  }
  if (!S_ISREG(st.st_mode)) {
    message = what + ": not a regular file";
    return KeyFileError::kNotRegularFile;
  }
  if ((st.st_mode & 077) != 0) {
    message = what + " has mode " + mode_text(st.st_mode) +
              ": group and others must have no access to a key (chmod 600 " + path + ")";
    return KeyFileError::kTooOpen;
  }
  // Read one byte more than the largest valid content, so a longer file is seen as such.
  std::uint8_t buf[2 * kAuthKeySize + 2];
  std::size_t n = 0;
  while (n < sizeof buf) {
    const ssize_t r = ::read(f.fd, buf + n, sizeof buf - n);
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) {
      message = what + ": read: " + std::strerror(errno);
      sodium_memzero(buf, sizeof buf);
      return KeyFileError::kUnreadable;
    }
    if (r == 0) break;
    n += static_cast<std::size_t>(r);
  }
  KeyFileError result = KeyFileError::kOk;
  if (n == kAuthKeySize) {
    std::memcpy(out.bytes.data(), buf, kAuthKeySize);
  } else if (n == 2 * kAuthKeySize || (n == 2 * kAuthKeySize + 1 && buf[n - 1] == '\n')) {
    for (std::size_t i = 0; i < kAuthKeySize && result == KeyFileError::kOk; ++i) {
      const int hi = hex_digit(buf[2 * i]);
      const int lo = hex_digit(buf[2 * i + 1]);
      if (hi < 0 || lo < 0) {
        message = what + ": 64 characters but not all hexadecimal digits";
        result = KeyFileError::kBadHex;
      } else {
        out.bytes[i] = static_cast<std::uint8_t>(hi * 16 + lo);
      }
    }
  } else {
    message = what + ": " + (n > 2 * kAuthKeySize + 1 ? std::string("more than 65") : std::to_string(n)) +
              " bytes; a key is 32 raw bytes or 64 hexadecimal digits";
    result = KeyFileError::kWrongSize;
  }
  sodium_memzero(buf, sizeof buf);
  if (result != KeyFileError::kOk) sodium_memzero(out.bytes.data(), out.bytes.size());
  return result;
}

KeyFileError create_key_file(const std::string& path, std::string& message) {
  const std::string what = "key file " + path;
  if (!ensure_sodium()) {
    message = what + ": libsodium: sodium_init failed";
    return KeyFileError::kCreateFailed;
  }
  Fd f;
  f.fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0600);
  if (f.fd < 0) {
    const int err = errno;
    message = what + ": " + std::strerror(err);
    return err == EEXIST ? KeyFileError::kExists : KeyFileError::kCreateFailed;
  }
  // The umask can only remove bits; set the mode explicitly anyway (documented: 0600).
  if (::fchmod(f.fd, 0600) != 0) {
    message = what + ": fchmod: " + std::strerror(errno);
    ::unlink(path.c_str());
    return KeyFileError::kCreateFailed;
  }
  AuthKey key;
  randombytes_buf(key.bytes.data(), key.bytes.size());
  std::size_t n = 0;
  while (n < key.bytes.size()) {
    const ssize_t w = ::write(f.fd, key.bytes.data() + n, key.bytes.size() - n);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) {
      message = what + ": write: " + std::strerror(errno);
      ::unlink(path.c_str());
      return KeyFileError::kCreateFailed;
    }
    n += static_cast<std::size_t>(w);
  }
  if (::fsync(f.fd) != 0) {
    message = what + ": fsync: " + std::strerror(errno);
    ::unlink(path.c_str());
    return KeyFileError::kCreateFailed;
  }
  return KeyFileError::kOk;
}

bool make_authenticator(const AuthConfig& config, std::unique_ptr<wire::Authenticator>& out, std::string& error) {
  out.reset();
  switch (config.kind) {
    case wire::AuthKind::kNone:
      return true;
    case wire::AuthKind::kHmacSha512_256: {
      if (config.key_file.empty()) {
        error = "authentication hmac-sha512-256 needs a key file (master.key_file); create one with laprob_keygen PATH";
        return false;
      }
      AuthKey key;
      if (load_key_file(config.key_file, key, error) != KeyFileError::kOk) return false;
      try {
        out = std::make_unique<HmacSha512_256>(key);
      } catch (const std::exception& e) {
        error = e.what();
        return false;
      }
      return true;
    }
    case wire::AuthKind::kBlake2b256:
    case wire::AuthKind::kTest:
      break;
  }
  error = std::string("authentication ") + auth_kind_name(config.kind) + " is not supported: laprobd verifies hmac-sha512-256 tags only";
  return false;
}

std::uint64_t random_session_nonce() {
  if (!ensure_sodium()) throw std::runtime_error("libsodium: sodium_init failed");
  std::uint64_t nonce = wire::kNoSession;
  while (nonce == wire::kNoSession) randombytes_buf(&nonce, sizeof nonce);
  return nonce;
}

}  // namespace laprob::teleop
