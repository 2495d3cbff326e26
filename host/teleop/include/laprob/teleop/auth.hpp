#pragma once
/// @file
/// Authentication of the master link: HMAC-SHA-512-256 (libsodium `crypto_auth`, 32-byte tag in
/// the datagram's mac field) with a pre-shared 32-byte key, and the key file it is read from.
///
/// One key authenticates both directions: master datagrams (console -> daemon) and status
/// datagrams (daemon -> console). The magic ("LPMI" / "LPTS") is inside the authenticated bytes, so
/// a datagram of one direction can never pass as one of the other. Replays are the decoder's job
/// (decoder.hpp: replay window, timestamp order).
///
/// Key file: exactly 32 raw bytes, or 64 hexadecimal digits (one optional trailing newline). It must
/// be a regular file that neither group nor others may access at all (mode 0600 or 0400, as ssh
/// requires of private keys). Create one with `laprob_keygen PATH` (or
/// `(umask 077 && head -c 32 /dev/urandom > PATH)`).

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "laprob/teleop/wire.hpp"

namespace laprob::teleop {

/// Key size of HMAC-SHA-512-256 (crypto_auth_KEYBYTES).
inline constexpr std::size_t kAuthKeySize = 32;

/// A pre-shared key. Wiped when destroyed.
struct AuthKey {
  std::array<std::uint8_t, kAuthKeySize> bytes{};
  AuthKey() = default;
  AuthKey(const AuthKey&) = default;
  AuthKey& operator=(const AuthKey&) = default;
  ~AuthKey();
};

/// How one end of the master link authenticates (configuration: master.authentication, key_file).
struct AuthConfig {
  wire::AuthKind kind = wire::AuthKind::kHmacSha512_256;  ///< kNone only when configured explicitly
  std::string key_file;                                   ///< required for kHmacSha512_256
};

/// The configuration name of an auth kind: "none", "hmac-sha512-256" ("blake2b-256", "test" for the
/// reserved numbers).
const char* auth_kind_name(wire::AuthKind kind);
/// Parses "none" / "hmac-sha512-256". False for anything else (the reserved kinds included).
bool parse_auth_kind(const std::string& text, wire::AuthKind& out);

/// HMAC-SHA-512-256 over the datagram bytes before the mac (libsodium crypto_auth). Verification
/// is constant-time (crypto_auth_verify).
class HmacSha512_256 final : public wire::Authenticator {
 public:
  /// Throws std::runtime_error if libsodium cannot be initialised.
  explicit HmacSha512_256(const AuthKey& key);
  wire::AuthKind kind() const override { return wire::AuthKind::kHmacSha512_256; }
  void sign(const std::uint8_t* message, std::size_t size, std::uint8_t* mac) const override;
  bool verify(const std::uint8_t* message, std::size_t size, const std::uint8_t* mac) const override;

 private:
  AuthKey key_;
};

/// Why a key file was refused.
enum class KeyFileError : std::uint8_t {
  kOk = 0,
  kMissing = 1,          ///< no such file (or a path component is missing)
  kUnreadable = 2,       ///< open or read failed (permission, I/O)
  kNotRegularFile = 3,   ///< a directory, device, FIFO, ...
  kTooOpen = 4,          ///< group or others have any permission (mode & 077): chmod 600
  kWrongSize = 5,        ///< neither 32 raw bytes nor 64 hex digits
  kBadHex = 6,           ///< 64 characters, but not all hexadecimal digits
  kExists = 7,           ///< create: the file exists already (never overwritten)
  kCreateFailed = 8,     ///< create: open / write / random failed
};

/// Short stable name of a key file error.
const char* to_string(KeyFileError e);

/// Reads a key file (see the file comment). On failure `message` names the file and the reason,
/// e.g. "key file /etc/laprob/master.key has mode 0644: group and others must have no access
/// (chmod 600 /etc/laprob/master.key)". The mode is checked on the opened file (fstat), so the
/// file checked is the file read.
KeyFileError load_key_file(const std::string& path, AuthKey& out, std::string& message);

/// Creates a new key file: 32 random bytes (libsodium randombytes_buf), mode 0600, never
/// overwriting (O_EXCL) nor following a symbolic link at `path`.
KeyFileError create_key_file(const std::string& path, std::string& message);

/// The authenticator an AuthConfig asks for: nullptr for kNone; for kHmacSha512_256 the key file
/// loaded. False, with `error` naming the file or the setting, when it cannot be made.
bool make_authenticator(const AuthConfig& config, std::unique_ptr<wire::Authenticator>& out, std::string& error);

/// A fresh session nonce for a master receiver: 64 bits from libsodium's randombytes (the OS
/// CSPRNG), never wire::kNoSession. Throws std::runtime_error if libsodium cannot be initialised.
std::uint64_t random_session_nonce();

}  // namespace laprob::teleop
