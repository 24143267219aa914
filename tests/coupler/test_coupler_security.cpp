// CurveZMQ on the coupling link ([coupling.security] curve = true) over tcp
// loopback: a peer without the keys can neither join nor inject frames, a
// solver whose key is not authorized is refused and the run says so, the
// key files are checked with errors naming the key; and the coupler listens
// only on the address its endpoint names.
#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <future>
#include <thread>

#include <zmq_addon.hpp>

#include "coupled_run.hpp"
#include "fdcosim/protocol/link_security.hpp"
#include "fdcosim/protocol/participant_link.hpp"

namespace fdcosim::testing {
namespace {

namespace fs = std::filesystem;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

/// A fresh folder with one key set (fdcosim-coupler --keygen) and the
/// [coupling.security] settings that use it.
struct KeySet {
  explicit KeySet(const std::string& name)
      : folder(fs::temp_directory_path() / ("fdcosim-keys-" + std::to_string(::getpid()) + "-" + name)) {
    fs::remove_all(folder);
    protocol::make_key_set(folder);
    settings.curve = true;
    settings.coupler_public_key = folder / "coupler.public";
    settings.coupler_secret_key = folder / "coupler.secret";
    settings.authorized_keys = folder / "authorized";
    settings.fe_public_key = folder / "fe.public";
    settings.fe_secret_key = folder / "fe.secret";
    settings.dem_public_key = folder / "dem.public";
    settings.dem_secret_key = folder / "dem.secret";
  }
  ~KeySet() { fs::remove_all(folder); }
  protocol::ClientKeys client(protocol::Role role) const { return *protocol::load_client_keys(settings, role); }

  fs::path folder;
  protocol::SecuritySettings settings;
};

coupler::CouplingSettings secured_coupling(const KeySet& keys) {
  coupler::CouplingSettings coupling = test_coupling();
  coupling.security = keys.settings;
  return coupling;
}

// (a) A stranger without CURVE (a plain DEALER, as any process on the network
// could open) connects during a run and sends a real hello and a real forces
// message of a step in progress. The handshake fails at the mechanism, so
// neither reaches the coupler: the run completes with exactly the result of
// the offline recurrence (bit for bit, as the unsecured runs), the stranger
// gets no answer, and the refusal is logged.
TEST(CouplerSecurity, StrangerWithoutKeysCannotJoinOrInject) {
  if (!zmq_has("curve")) GTEST_SKIP() << "this libzmq has no CURVE";
  const KeySet keys("stranger");
  auto coupling = secured_coupling(keys);
  coupling.n_steps = 200;
  LiveCoupler live(Transport::tcp, coupling);
  PeerScript fe, dem;
  fe.role = protocol::Role::fe;
  dem.role = protocol::Role::dem;
  fe.endpoint = dem.endpoint = live.endpoint();
  fe.curve = keys.client(protocol::Role::fe);
  dem.curve = keys.client(protocol::Role::dem);
  fe.step_seconds = 0.003;  // 200 steps: about 0.6 s, so the stranger comes mid-run
  auto fe_result = std::async(std::launch::async, run_scripted, fe);
  auto dem_result = std::async(std::launch::async, run_scripted, dem);
  ASSERT_TRUE(live.wait_until_started(20.0)) << "the authorized peers never joined";

  zmq::context_t context(1);
  zmq::socket_t stranger(context, zmq::socket_type::dealer);
  stranger.set(zmq::sockopt::linger, 0);
  stranger.connect(live.endpoint());
  protocol::Hello hello;
  hello.role = protocol::Role::fe;
  hello.solver_name = "stranger";
  hello.solver_version = "0";
  hello.stable_dt = 1e-5;
  hello.interface = cylinder_mesh(fe.around, fe.along);
  const std::size_t n_vertices = hello.interface->coordinates.size() / 3;
  protocol::send_message(stranger, protocol::make_hello(hello));
  protocol::send_message(stranger, protocol::make_forces(protocol::Role::dem, 5, 5e-5,
                                                          protocol::OutFrame::float64_copy(
                                                              std::vector<double>(3 * n_vertices, 1e6))));
  stranger.set(zmq::sockopt::rcvtimeo, 300);
  std::vector<zmq::message_t> reply;
  EXPECT_FALSE(zmq::recv_multipart(stranger, std::back_inserter(reply))) << "the stranger got an answer";

  EXPECT_EQ(live.failure().get(), "");
  const PeerResult fe_run = fe_result.get();
  EXPECT_EQ(fe_run.error, "");
  EXPECT_EQ(dem_result.get().error, "");
  EXPECT_EQ(fe_run.final_state, reference_fe_state(cylinder_mesh(fe.around, fe.along), coupler::Scheme::serial, 200));
  EXPECT_EQ(live.summary().ignored_messages, 0u) << "a stranger's frame reached the coupler";
  const std::string log = live.log();
  EXPECT_TRUE(contains(log, "refused a connection on tcp://127.0.0.1:")) << log;
  EXPECT_TRUE(contains(log, "no CURVE")) << log;
}

/// A secured run over tcp whose DEM has its keys and whose FE has `fe_keys`
/// (none: a plain link); the coupler waits 3 s for them.
CoupledRun run_with_fe_keys(const KeySet& keys, std::optional<protocol::ClientKeys> fe_keys) {
  auto coupling = secured_coupling(keys);
  coupling.startup_timeout = 3.0;
  PeerScript fe, dem;
  fe.curve = std::move(fe_keys);
  dem.curve = keys.client(protocol::Role::dem);
  return run_coupled(Transport::tcp, coupling, fe, dem);
}

// (b) A solver with a valid CURVE key pair that is not among the authorized
// keys (another key set's fe key): ZAP refuses it; the coupler logs the
// peer's address and key, its startup timeout names the missing participant
// and the refusal, the refused solver gets a clear error at once (not its
// handshake timeout), and the authorized DEM is stopped.
TEST(CouplerSecurity, SolverWithAnUnknownKeyIsRefused) {
  if (!zmq_has("curve")) GTEST_SKIP() << "this libzmq has no CURVE";
  const KeySet keys("authorized"), other("unknown");
  protocol::ClientKeys fe_keys = other.client(protocol::Role::fe);
  fe_keys.coupler_public_key = keys.client(protocol::Role::fe).coupler_public_key;  // the right coupler
  const auto begin = std::chrono::steady_clock::now();
  const CoupledRun run = run_with_fe_keys(keys, fe_keys);
  EXPECT_TRUE(contains(run.failure, "participant(s) fe did not connect within 3 s")) << run.failure;
  EXPECT_TRUE(contains(run.failure, "from 127.0.0.1")) << run.failure;
  EXPECT_TRUE(contains(run.failure, "unknown public key " + fe_keys.public_key)) << run.failure;
  EXPECT_TRUE(contains(run.fe.error, "refused this solver's CURVE key")) << run.fe.error;
  EXPECT_TRUE(contains(run.fe.error, "fe_public_key is not among the coupler's authorized_keys")) << run.fe.error;
  EXPECT_TRUE(run.dem.stopped) << run.dem.error;
  // The startup timeout (3 s) plus the peers' stop: well below the refused
  // solver's own 10 s handshake timeout.
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count(), 8.0);
}

// A solver that trusts another coupler's public key (a key set mixed up):
// the coupler cannot read its handshake and logs the refusal, and the solver stops
// at once, pointing at coupler_public_key.
TEST(CouplerSecurity, SolverWithTheWrongCouplerKeyIsRefused) {
  if (!zmq_has("curve")) GTEST_SKIP() << "this libzmq has no CURVE";
  const KeySet keys("right"), other("wrong");
  protocol::ClientKeys fe_keys = keys.client(protocol::Role::fe);
  fe_keys.coupler_public_key = other.client(protocol::Role::fe).coupler_public_key;
  const CoupledRun run = run_with_fe_keys(keys, fe_keys);
  EXPECT_TRUE(contains(run.failure, "participant(s) fe did not connect")) << run.failure;
  // The coupler sees its side of the broken handshake, or the peer hanging up first (a race).
  EXPECT_TRUE(contains(run.failure, "at authentication, last on tcp://127.0.0.1:")) << run.failure;
  EXPECT_TRUE(contains(run.failure, "broken CURVE handshake") || contains(run.failure, "hung up during the handshake"))
      << run.failure;
  EXPECT_TRUE(contains(run.fe.error, "closed the connection during the CURVE handshake")) << run.fe.error;
  EXPECT_TRUE(contains(run.fe.error, "coupler_public_key")) << run.fe.error;
}

// A solver without keys against a coupler that requires them is told so
// by its own link, at once.
TEST(CouplerSecurity, PlainSolverIsToldTheCouplerRequiresCurve) {
  if (!zmq_has("curve")) GTEST_SKIP() << "this libzmq has no CURVE";
  const KeySet keys("plain");
  const CoupledRun run = run_with_fe_keys(keys, std::nullopt);
  EXPECT_TRUE(contains(run.fe.error, "requires CURVE authentication")) << run.fe.error;
  EXPECT_TRUE(contains(run.failure, "participant(s) fe did not connect")) << run.failure;
}

void write_text(const fs::path& file, const std::string& text) { std::ofstream(file) << text; }

std::string error_of(const std::function<void()>& action) {
  try {
    action();
  } catch (const std::exception& error) {
    return error.what();
  }
  return "";
}

// A bad, missing or mismatched key file is an error naming the case key,
// the file and what was expected.
TEST(CouplerSecurity, KeyFileErrorsNameTheKeyAndTheFile) {
  if (!zmq_has("curve")) GTEST_SKIP() << "this libzmq has no CURVE";
  KeySet keys("errors");
  const fs::path secret = keys.settings.coupler_secret_key;
  write_text(secret, "# truncated\nabc\n");
  std::string error = error_of([&] { protocol::load_server_keys(keys.settings); });
  EXPECT_TRUE(contains(error, "coupler_secret_key = \"" + secret.string() + "\"")) << error;
  EXPECT_TRUE(contains(error, "line 2 is not a CURVE key: expected 40 Z85 characters")) << error;

  fs::remove(secret);
  error = error_of([&] { protocol::load_server_keys(keys.settings); });
  EXPECT_TRUE(contains(error, "coupler_secret_key = \"" + secret.string() + "\": cannot read the file")) << error;

  // The fe's public key swapped for the dem's: not the pair of fe_secret_key.
  keys.settings.fe_public_key = keys.settings.dem_public_key;
  error = error_of([&] { protocol::load_client_keys(keys.settings, protocol::Role::fe); });
  EXPECT_TRUE(contains(error, "fe_public_key = \"" + keys.settings.dem_public_key.string() +
                                  "\" is not the public key of fe_secret_key"))
      << error;

  fs::remove_all(keys.settings.authorized_keys);
  fs::create_directories(keys.settings.authorized_keys);
  keys.settings.coupler_secret_key = keys.folder / "dem.secret";  // any valid key
  error = error_of([&] { protocol::load_server_keys(keys.settings); });
  EXPECT_TRUE(contains(error, "authorized_keys")) << error;
  EXPECT_TRUE(contains(error, "no client public key in it")) << error;
}

// The case's [coupling.security] keys resolve against the case's folder,
// and curve = true without every key file named is refused naming the key.
TEST(CouplerSecurity, CaseKeysResolveAgainstTheCaseFolder) {
  const fs::path folder = fs::temp_directory_path() / ("fdcosim-security-case-" + std::to_string(::getpid()));
  fs::create_directories(folder);
  const std::string keys =
      "coupler_public_key = \"keys/coupler.public\"\ncoupler_secret_key = \"keys/coupler.secret\"\n"
      "authorized_keys = \"keys/authorized\"\nfe_public_key = \"keys/fe.public\"\nfe_secret_key = \"keys/fe.secret\"\n"
      "dem_public_key = \"keys/dem.public\"\n";
  write_text(folder / "case.toml", "[coupling.security]\ncurve = true\n" + keys + "dem_secret_key = \"keys/dem.secret\"\n");
  const protocol::SecuritySettings settings =
      protocol::read_security_settings(casefile::CaseFile::load(folder / "case.toml"));
  EXPECT_TRUE(settings.curve);
  EXPECT_EQ(settings.authorized_keys, folder / "keys" / "authorized");
  EXPECT_EQ(settings.dem_secret_key, folder / "keys" / "dem.secret");

  write_text(folder / "case.toml", "[coupling.security]\ncurve = true\n" + keys);
  const std::string error =
      error_of([&] { protocol::read_security_settings(casefile::CaseFile::load(folder / "case.toml")); });
  EXPECT_TRUE(contains(error, "coupling.security.dem_secret_key")) << error;
  EXPECT_TRUE(contains(error, "missing: curve = true needs every key file named")) << error;
  fs::remove_all(folder);
}

/// A local IPv4 address other than loopback, if the machine has one.
std::string other_local_address() {
  ifaddrs* list = nullptr;
  if (getifaddrs(&list) != 0) return "";
  std::string found;
  for (ifaddrs* a = list; a && found.empty(); a = a->ifa_next) {
    if (!a->ifa_addr || a->ifa_addr->sa_family != AF_INET) continue;
    const auto* address = reinterpret_cast<const sockaddr_in*>(a->ifa_addr);
    if ((ntohl(address->sin_addr.s_addr) >> 24) == 127) continue;
    char text[INET_ADDRSTRLEN];
    inet_ntop(AF_INET, &address->sin_addr, text, sizeof text);
    found = text;
  }
  freeifaddrs(list);
  return found;
}

/// Whether a TCP connection to address:port is accepted.
bool tcp_reachable(const std::string& address, int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in target{};
  target.sin_family = AF_INET;
  target.sin_port = htons(static_cast<std::uint16_t>(port));
  inet_pton(AF_INET, address.c_str(), &target.sin_addr);
  const bool connected = ::connect(fd, reinterpret_cast<const sockaddr*>(&target), sizeof target) == 0;
  ::close(fd);
  return connected;
}

// The coupler binds exactly the endpoint the case names: on 127.0.0.1 it
// is reachable there and not through the machine's other address.
TEST(CouplerBinds, OnlyTheAddressTheEndpointNames) {
  const std::string other = other_local_address();
  if (other.empty()) GTEST_SKIP() << "this machine has no IPv4 address besides loopback to try";
  zmq::context_t context(1);
  coupler::CouplerConfig config;
  config.coupling = test_coupling();
  coupler::Coupler coupler(context, config);
  const std::string bound = coupler.bind("tcp://127.0.0.1:*");
  const int port = std::stoi(bound.substr(bound.rfind(':') + 1));
  EXPECT_TRUE(tcp_reachable("127.0.0.1", port)) << bound;
  EXPECT_FALSE(tcp_reachable(other, port)) << bound << " answered on " << other;
}

}  // namespace
}  // namespace fdcosim::testing
