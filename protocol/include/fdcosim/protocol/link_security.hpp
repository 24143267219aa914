// CurveZMQ for the coupling link: the [coupling.security] keys of a case,
// the key files (ZeroMQ's Z85 text, 40 characters, as zmq_curve_keypair and
// libzmq's curve_keygen make them) and making a set of keys.
//
// The coupler's ROUTER is a CURVE server with its secret key and accepts a
// client only when the client's public key is among authorized_keys (its
// ZAP handler, coupler.cpp); each solver's DEALER is a CURVE client with its
// own key pair and the coupler's public key, so it talks only to that
// coupler. Every host needs only its own files: the coupler's secret key and
// the authorized keys on the coupler's host, a solver's pair and the
// coupler's public key on that solver's host (coupler/README.md, "Security").
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "fdcosim/case/case_reader.hpp"
#include "fdcosim/protocol/wire_types.hpp"

namespace fdcosim::protocol {

/// [coupling.security], every path resolved against the case's folder.
struct SecuritySettings {
  bool curve = false;
  std::filesystem::path coupler_public_key;  ///< solvers: the coupler they accept
  std::filesystem::path coupler_secret_key;  ///< the coupler only
  std::filesystem::path authorized_keys;     ///< the coupler only: a key file or a folder of them
  std::filesystem::path fe_public_key, fe_secret_key;
  std::filesystem::path dem_public_key, dem_secret_key;
};

/// Reads and finishes [coupling.security] of a case (absent: curve off);
/// relative paths resolve against the case's folder ([case] base_dir when
/// given). With curve = true every key of the section must be given; the
/// files are read only by the process that needs them (load_server_keys,
/// load_client_keys).
SecuritySettings read_security_settings(const casefile::CaseFile& file);

/// A solver's CURVE keys, Z85 text.
struct ClientKeys {
  std::string coupler_public_key;
  std::string public_key;
  std::string secret_key;
};

/// The coupler's CURVE keys, Z85 text.
struct ServerKeys {
  std::string secret_key;
  std::vector<std::string> authorized;  ///< client public keys allowed to connect
};

/// Throws unless this libzmq was built with CURVE (zmq_has("curve")).
void require_curve(const std::string& why);

/// One key from a key file: its only line that is neither empty nor a
/// comment ('#'), 40 Z85 characters. `key_name` names the case key in errors.
std::string read_key_file(const std::filesystem::path& file, const std::string& key_name);

/// The keys of `role`'s link (fe or dem); nullopt when curve is off. Checks
/// that the public key belongs to the secret key.
std::optional<ClientKeys> load_client_keys(const SecuritySettings& settings, Role role);
/// The coupler's keys; nullopt when curve is off. authorized_keys is a file
/// (one key a line) or a folder whose every regular file is such a file.
std::optional<ServerKeys> load_server_keys(const SecuritySettings& settings);

/// Writes a new key pair for the coupler, the fe and the dem into `folder`
/// (NAME.public, NAME.secret readable by the owner only) and the solvers'
/// public keys into folder/authorized/; refuses to overwrite a key. Returns
/// the [coupling.security] lines that use them.
std::string make_key_set(const std::filesystem::path& folder);

}  // namespace fdcosim::protocol
