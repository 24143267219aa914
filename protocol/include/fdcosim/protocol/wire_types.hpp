// The vocabulary of the fdcosim wire protocol: who sends, what kind of
// message, and what kind of array a payload frame holds.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace fdcosim::protocol {

/// Version of the message schema below. Bumped whenever the layout of the
/// header or of any payload changes; peers of another version are refused.
inline constexpr std::uint16_t protocol_version = 2;

/// The four bytes every header frame starts with.
inline constexpr char signature[4] = {'F', 'D', 'C', 'S'};

/// Who sent a message. The numbers are on the wire: never renumber.
enum class Role : std::uint8_t { coupler = 0, fe = 1, dem = 2 };

/// What a message is. The numbers are on the wire: never renumber.
enum class MessageType : std::uint16_t {
  hello = 1,            ///< participant -> coupler: who I am, my stable dt, my interface
  start = 2,            ///< coupler -> participant: the coupling dt, run length, output dir
  positions = 3,        ///< interface positions and velocities (+ optional monitor)
  forces = 4,           ///< interface forces
  timestep_update = 5,  ///< participant: my stable dt changed; coupler: the new coupling dt
  error = 6,            ///< text: the sender failed or refuses the receiver
  stop = 7,             ///< coupler -> participant: stop now, with the reason
  ping = 8,             ///< coupler -> participant: are you there?
  pong = 9,             ///< participant -> coupler: yes
  done = 10,            ///< participant -> coupler: I finished the last step
  checkpoint = 11,      ///< coupler -> participant: write your checkpoint of the start of this step
  checkpoint_written = 12,  ///< participant -> coupler: my part of that checkpoint is on the disk
};

/// Element type of a payload frame. The numbers are on the wire.
enum class DType : std::uint8_t { float64 = 1, int64 = 2, text = 3 };

/// Bytes per element of a payload frame of this type (text: 1 byte per char).
std::size_t element_size(DType dtype);

std::string to_string(Role role);
std::string to_string(MessageType type);
std::string to_string(DType dtype);

/// Parse "fe", "dem" or "coupler"; std::nullopt for anything else.
std::optional<Role> parse_role(const std::string& name);

/// True when the raw wire value names a known enumerator.
bool is_known_role(std::uint8_t raw);
bool is_known_message_type(std::uint16_t raw);
bool is_known_dtype(std::uint8_t raw);

}  // namespace fdcosim::protocol
