#include "fdcosim/protocol/link_security.hpp"

#include <sys/stat.h>

#include <array>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <zmq.h>

namespace fdcosim::protocol {
namespace {

constexpr std::size_t z85_key_length = 40;  // 32 bytes in Z85

struct KeyNames {
  const char* public_key;
  const char* secret_key;
};

KeyNames key_names(Role role) {
  if (role == Role::fe) return {"fe_public_key", "fe_secret_key"};
  if (role == Role::dem) return {"dem_public_key", "dem_secret_key"};
  throw std::invalid_argument("the coupler's keys are not a solver's keys");
}

std::string describe(const std::string& key_name, const std::filesystem::path& file) {
  return "[coupling.security] " + key_name + " = \"" + file.string() + "\"";
}

bool is_z85_key(const std::string& text) {
  if (text.size() != z85_key_length) return false;
  std::array<std::uint8_t, 32> bytes{};
  return zmq_z85_decode(bytes.data(), text.c_str()) != nullptr;
}

/// The keys of a key file: its lines that are neither blank nor comments.
std::vector<std::string> key_lines(const std::filesystem::path& file, const std::string& key_name) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error(describe(key_name, file) + ": cannot read the file (missing? make keys with "
                                    "fdcosim-coupler --keygen DIR)");
  std::vector<std::string> keys;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    const std::string key = line.substr(first, line.find_last_not_of(" \t\r") + 1 - first);
    if (!is_z85_key(key))
      throw std::runtime_error(describe(key_name, file) + ": line " + std::to_string(number) + " is not a CURVE key: " +
                               "expected 40 Z85 characters (as zmq_curve_keypair or curve_keygen print them), got " +
                               std::to_string(key.size()) + " characters");
    keys.push_back(key);
  }
  return keys;
}

std::filesystem::path required_path(const std::filesystem::path& path, const char* key_name) {
  if (path.empty()) throw std::runtime_error(std::string("[coupling.security] ") + key_name + " is missing");
  return path;
}

/// Whether `public_key` is the public half of `secret_key`.
void check_pair(const std::string& public_key, const std::string& secret_key, const std::string& public_name,
                const std::filesystem::path& public_file, const std::string& secret_name) {
  std::array<char, z85_key_length + 1> derived{};
  if (zmq_curve_public(derived.data(), secret_key.c_str()) != 0)
    throw std::runtime_error("[coupling.security] " + secret_name + ": cannot derive its public key (" +
                             zmq_strerror(zmq_errno()) + ")");
  if (public_key != derived.data())
    throw std::runtime_error(describe(public_name, public_file) + " is not the public key of " + secret_name +
                             " (the two files come from different key pairs)");
}

void write_key(const std::filesystem::path& file, const std::string& comment, const std::string& key, bool secret) {
  if (std::filesystem::exists(file))
    throw std::runtime_error(file.string() + " exists already: keys are never overwritten (remove it first)");
  {
    std::ofstream out(file);
    if (!out) throw std::runtime_error("cannot write " + file.string());
    out << "# " << comment << "\n" << key << "\n";
    if (!out.flush()) throw std::runtime_error("cannot write " + file.string());
  }
  if (secret) ::chmod(file.c_str(), S_IRUSR | S_IWUSR);
}

}  // namespace

SecuritySettings read_security_settings(const casefile::CaseFile& file) {
  SecuritySettings settings;
  const std::optional<casefile::Section> coupling = file.root().optional_section("coupling");
  const std::optional<casefile::Section> section = coupling ? coupling->optional_section("security") : std::nullopt;
  if (!section) return settings;
  const auto file_path = [&](const char* key, const char* doc) -> std::filesystem::path {
    if (!section->has(key)) return {};
    const std::string name = section->required_text(key, {}, doc);
    if (name.empty()) section->fail(key, std::string("expected ") + doc);
    return file.resolve(name).lexically_normal();
  };
  settings.curve = section->boolean("curve", false,
                                    "encrypt the coupling link and accept only the authorized solvers (CurveZMQ)");
  const char* file_doc = "a key file in Z85 text (fdcosim-coupler --keygen DIR makes one set)";
  settings.coupler_public_key = file_path("coupler_public_key", file_doc);
  settings.coupler_secret_key = file_path("coupler_secret_key", file_doc);
  settings.authorized_keys =
      file_path("authorized_keys", "a file of client public keys, one a line, or a folder of such files");
  settings.fe_public_key = file_path("fe_public_key", file_doc);
  settings.fe_secret_key = file_path("fe_secret_key", file_doc);
  settings.dem_public_key = file_path("dem_public_key", file_doc);
  settings.dem_secret_key = file_path("dem_secret_key", file_doc);
  section->finish();
  if (settings.curve) {
    // Each process reads only its own files, but a case names them all, so
    // that one case file serves every host.
    const std::pair<const char*, const std::filesystem::path*> needed[] = {
        {"coupler_public_key", &settings.coupler_public_key}, {"coupler_secret_key", &settings.coupler_secret_key},
        {"authorized_keys", &settings.authorized_keys},       {"fe_public_key", &settings.fe_public_key},
        {"fe_secret_key", &settings.fe_secret_key},           {"dem_public_key", &settings.dem_public_key},
        {"dem_secret_key", &settings.dem_secret_key}};
    for (const auto& [name, path] : needed)
      if (path->empty()) section->fail(name, "missing: curve = true needs every key file named (" + std::string(file_doc) + ")");
  }
  return settings;
}

void require_curve(const std::string& why) {
  if (!zmq_has("curve"))
    throw std::runtime_error(why + " needs CurveZMQ, but this libzmq was built without it (zmq_has(\"curve\") is "
                             "false): install a libzmq built with libsodium or its own tweetnacl");
}

std::string read_key_file(const std::filesystem::path& file, const std::string& key_name) {
  const std::vector<std::string> keys = key_lines(file, key_name);
  if (keys.size() != 1)
    throw std::runtime_error(describe(key_name, file) + ": expected exactly one key (40 Z85 characters on a line), "
                             "found " + std::to_string(keys.size()));
  return keys.front();
}

std::optional<ClientKeys> load_client_keys(const SecuritySettings& settings, Role role) {
  if (!settings.curve) return std::nullopt;
  require_curve("[coupling.security] curve = true");
  const KeyNames names = key_names(role);
  const std::filesystem::path& public_file = role == Role::fe ? settings.fe_public_key : settings.dem_public_key;
  const std::filesystem::path& secret_file = role == Role::fe ? settings.fe_secret_key : settings.dem_secret_key;
  ClientKeys keys;
  keys.coupler_public_key = read_key_file(required_path(settings.coupler_public_key, "coupler_public_key"),
                                          "coupler_public_key");
  keys.public_key = read_key_file(required_path(public_file, names.public_key), names.public_key);
  keys.secret_key = read_key_file(required_path(secret_file, names.secret_key), names.secret_key);
  check_pair(keys.public_key, keys.secret_key, names.public_key, public_file, names.secret_key);
  return keys;
}

std::optional<ServerKeys> load_server_keys(const SecuritySettings& settings) {
  if (!settings.curve) return std::nullopt;
  require_curve("[coupling.security] curve = true");
  ServerKeys keys;
  keys.secret_key = read_key_file(required_path(settings.coupler_secret_key, "coupler_secret_key"),
                                  "coupler_secret_key");
  const std::filesystem::path& authorized = required_path(settings.authorized_keys, "authorized_keys");
  if (std::filesystem::is_directory(authorized)) {
    for (const auto& entry : std::filesystem::directory_iterator(authorized))
      if (entry.is_regular_file())
        for (std::string& key : key_lines(entry.path(), "authorized_keys")) keys.authorized.push_back(std::move(key));
  } else {
    keys.authorized = key_lines(authorized, "authorized_keys");
  }
  if (keys.authorized.empty())
    throw std::runtime_error(describe("authorized_keys", authorized) +
                             ": no client public key in it, so no solver could connect (expected the solvers' "
                             "*.public files, 40 Z85 characters on a line)");
  return keys;
}

std::string make_key_set(const std::filesystem::path& folder) {
  require_curve("fdcosim-coupler --keygen");
  std::filesystem::create_directories(folder / "authorized");
  for (const char* name : {"coupler", "fe", "dem"}) {
    std::array<char, z85_key_length + 1> public_key{}, secret_key{};
    if (zmq_curve_keypair(public_key.data(), secret_key.data()) != 0)
      throw std::runtime_error(std::string("zmq_curve_keypair failed: ") + zmq_strerror(zmq_errno()));
    const std::string who = std::string("fdcosim ") + name;
    write_key(folder / (std::string(name) + ".secret"), who + " CURVE secret key: keep it on " + name + "'s host only",
              secret_key.data(), true);
    write_key(folder / (std::string(name) + ".public"), who + " CURVE public key", public_key.data(), false);
    if (std::string(name) != "coupler")
      write_key(folder / "authorized" / (std::string(name) + ".public"), who + " CURVE public key", public_key.data(),
                false);
  }
  const std::filesystem::path f = folder;
  std::ostringstream lines;
  lines << "[coupling.security]\ncurve = true\n"
        << "coupler_public_key = \"" << (f / "coupler.public").string() << "\"\n"
        << "coupler_secret_key = \"" << (f / "coupler.secret").string() << "\"\n"
        << "authorized_keys = \"" << (f / "authorized").string() << "\"\n"
        << "fe_public_key = \"" << (f / "fe.public").string() << "\"\n"
        << "fe_secret_key = \"" << (f / "fe.secret").string() << "\"\n"
        << "dem_public_key = \"" << (f / "dem.public").string() << "\"\n"
        << "dem_secret_key = \"" << (f / "dem.secret").string() << "\"\n";
  return lines.str();
}

}  // namespace fdcosim::protocol
