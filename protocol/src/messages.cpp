#include "fdcosim/protocol/messages.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "fdcosim/protocol/decode_error.hpp"

namespace fdcosim::protocol {
namespace {

using Kind = DecodeError::Kind;

[[noreturn]] void schema_error(const InMessage& message, const std::string& what) {
  throw DecodeError(Kind::bad_schema, to_string(message.header.type) + " message from " +
                                          to_string(message.header.sender) + ": " + what);
}

void expect_frames(const InMessage& message, std::size_t at_least, std::size_t at_most) {
  const auto n = message.frames.size();
  if (n < at_least || n > at_most)
    schema_error(message, "has " + std::to_string(n) + " payload frames, expected " +
                              (at_least == at_most ? std::to_string(at_least)
                                                   : std::to_string(at_least) + " to " + std::to_string(at_most)));
}

void expect_sender(const InMessage& message, std::initializer_list<Role> allowed) {
  for (Role role : allowed)
    if (message.header.sender == role) return;
  schema_error(message, "this message type may not come from " + to_string(message.header.sender));
}

ArrayView<double> float64_frame(const InMessage& message, std::size_t index, std::size_t expected_count) {
  const auto values = message.frames[index].float64();
  if (values.size() != expected_count)
    schema_error(message, "frame " + std::to_string(index) + " holds " + std::to_string(values.size()) +
                              " values, expected " + std::to_string(expected_count));
  return values;
}

ArrayView<std::int64_t> int64_frame(const InMessage& message, std::size_t index, std::size_t expected_count) {
  const auto values = message.frames[index].int64();
  if (values.size() != expected_count)
    schema_error(message, "frame " + std::to_string(index) + " holds " + std::to_string(values.size()) +
                              " values, expected " + std::to_string(expected_count));
  return values;
}

ArrayView<double> xyz_frame(const InMessage& message, std::size_t index) {
  const auto values = message.frames[index].float64();
  if (values.size() % 3 != 0)
    schema_error(message, "frame " + std::to_string(index) + " holds " + std::to_string(values.size()) +
                              " values, not a multiple of 3 (x, y, z per vertex)");
  return values;
}

OutMessage message_of(MessageType type, Role sender, std::uint64_t step, double time) {
  OutMessage message;
  message.header.type = type;
  message.header.sender = sender;
  message.header.step = step;
  message.header.time = time;
  return message;
}

double positive(const InMessage& message, double value, const char* what) {
  if (!(value > 0.0)) schema_error(message, std::string(what) + " = " + std::to_string(value) + ", expected > 0");
  return value;
}

}  // namespace

void InterfaceMesh::validate() const {
  auto fail = [](const std::string& what) { throw DecodeError(Kind::bad_schema, "interface mesh: " + what); };
  if (coordinates.size() != 3 * node_ids.size())
    fail(std::to_string(coordinates.size()) + " coordinates for " + std::to_string(node_ids.size()) +
         " nodes, expected 3 per node");
  if (quads.size() % 4 != 0) fail(std::to_string(quads.size()) + " quad node indices, not a multiple of 4");
  for (double c : coordinates)
    if (!std::isfinite(c)) fail("non-finite node coordinate");
  if (!node_masses.empty() && node_masses.size() != node_ids.size())
    fail(std::to_string(node_masses.size()) + " node masses for " + std::to_string(node_ids.size()) + " nodes");
  for (double m : node_masses)
    if (!(m > 0.0) || !std::isfinite(m)) fail("node mass " + std::to_string(m) + ", expected > 0 and finite");
  const auto n = static_cast<std::int64_t>(node_ids.size());
  for (std::size_t q = 0; q < n_quads(); ++q) {
    std::set<std::int64_t> corners;
    for (int k = 0; k < 4; ++k) {
      const auto node = quads[4 * q + k];
      if (node < 0 || node >= n)
        fail("quad " + std::to_string(q) + " names node index " + std::to_string(node) + ", outside 0.." +
             std::to_string(n - 1));
      corners.insert(node);
    }
    if (corners.size() != 4) fail("quad " + std::to_string(q) + " repeats a node");
  }
}

OutMessage make_hello(const Hello& hello) {
  OutMessage message = message_of(MessageType::hello, hello.role, 0, 0.0);
  message.frames.push_back(OutFrame::text(hello.solver_name));
  message.frames.push_back(OutFrame::text(hello.solver_version));
  message.frames.push_back(OutFrame::float64_copy(&hello.stable_dt, 1));
  if (hello.interface) {
    message.frames.push_back(OutFrame::int64_copy(hello.interface->node_ids));
    message.frames.push_back(OutFrame::float64_copy(hello.interface->coordinates));
    message.frames.push_back(OutFrame::int64_copy(hello.interface->quads));
    if (!hello.interface->node_masses.empty())
      message.frames.push_back(OutFrame::float64_copy(hello.interface->node_masses));
  }
  return message;
}

Hello parse_hello(const InMessage& message) {
  expect_sender(message, {Role::fe, Role::dem});
  expect_frames(message, 3, 7);
  if (message.frames.size() == 4 || message.frames.size() == 5)
    schema_error(message, "has " + std::to_string(message.frames.size()) + " payload frames, expected 3, 6 or 7");
  Hello hello;
  hello.role = message.header.sender;
  hello.solver_name = std::string(message.frames[0].text());
  hello.solver_version = std::string(message.frames[1].text());
  hello.stable_dt = positive(message, float64_frame(message, 2, 1)[0], "stable dt");
  if (message.frames.size() >= 6) {
    InterfaceMesh mesh;
    mesh.node_ids = message.frames[3].int64().to_vector();
    mesh.coordinates = message.frames[4].float64().to_vector();
    mesh.quads = message.frames[5].int64().to_vector();
    if (message.frames.size() == 7) mesh.node_masses = message.frames[6].float64().to_vector();
    mesh.validate();
    hello.interface = std::move(mesh);
  }
  return hello;
}

OutMessage make_start(const StartInfo& start) {
  OutMessage message = message_of(MessageType::start, Role::coupler, 0, 0.0);
  const double reals[3] = {start.dt, start.end_time, start.timeout};
  const std::int64_t counts[3] = {static_cast<std::int64_t>(start.n_steps), static_cast<std::int64_t>(start.subcycles),
                                  static_cast<std::int64_t>(start.n_vertices)};
  message.frames.push_back(OutFrame::float64_copy(reals, 3));
  message.frames.push_back(OutFrame::int64_copy(counts, 3));
  message.frames.push_back(OutFrame::text(start.output_dir));
  message.frames.push_back(OutFrame::int64_copy(start.triangles));
  message.frames.push_back(OutFrame::float64_copy(start.vertex_coordinates));
  message.frames.push_back(OutFrame::float64_copy(start.vertex_masses));
  const std::int64_t resume_step = static_cast<std::int64_t>(start.resume_step);
  message.frames.push_back(OutFrame::int64_copy(&resume_step, 1));
  message.frames.push_back(OutFrame::float64_copy(&start.resume_time, 1));
  message.frames.push_back(OutFrame::text(start.resume_file));
  return message;
}

StartInfo parse_start(const InMessage& message) {
  expect_sender(message, {Role::coupler});
  expect_frames(message, 9, 9);
  StartInfo start;
  const auto reals = float64_frame(message, 0, 3);
  start.dt = positive(message, reals[0], "dt");
  start.end_time = reals[1];
  start.timeout = positive(message, reals[2], "timeout");
  const auto counts = int64_frame(message, 1, 3);
  if (counts[0] < 0 || counts[1] < 1 || counts[2] < 0)
    schema_error(message, "n_steps, subcycles, n_vertices = " + std::to_string(counts[0]) + ", " +
                              std::to_string(counts[1]) + ", " + std::to_string(counts[2]) +
                              ": expected >= 0, >= 1, >= 0");
  start.n_steps = static_cast<std::uint64_t>(counts[0]);
  start.subcycles = static_cast<std::uint32_t>(counts[1]);
  start.n_vertices = static_cast<std::uint64_t>(counts[2]);
  start.output_dir = std::string(message.frames[2].text());
  start.triangles = message.frames[3].int64().to_vector();
  start.vertex_coordinates = xyz_frame(message, 4).to_vector();
  if (start.triangles.size() % 3 != 0) schema_error(message, "triangle indices are not a multiple of 3");
  for (auto v : start.triangles)
    if (v < 0 || static_cast<std::uint64_t>(v) >= start.n_vertices)
      schema_error(message, "triangle vertex index " + std::to_string(v) + " outside the interface's vertices");
  if (!start.vertex_coordinates.empty() && start.vertex_coordinates.size() != 3 * start.n_vertices)
    schema_error(message, "vertex coordinates do not match the vertex count");
  start.vertex_masses = message.frames[5].float64().to_vector();
  if (!start.vertex_masses.empty() && start.vertex_masses.size() != start.n_vertices)
    schema_error(message, "vertex masses do not match the vertex count");
  for (double m : start.vertex_masses) positive(message, m, "vertex mass");
  const std::int64_t resume_step = int64_frame(message, 6, 1)[0];
  start.resume_time = float64_frame(message, 7, 1)[0];
  start.resume_file = std::string(message.frames[8].text());
  if (resume_step < 0 || !std::isfinite(start.resume_time) || start.resume_time < 0.0 ||
      (start.resume_file.empty() && (resume_step != 0 || start.resume_time != 0.0)))
    schema_error(message, "resume step " + std::to_string(resume_step) + ", time " + std::to_string(start.resume_time) +
                              ", file \"" + start.resume_file + "\": expected a step >= 0 and a time >= 0 with a file, "
                              "or 0, 0 and no file");
  start.resume_step = static_cast<std::uint64_t>(resume_step);
  return start;
}

OutMessage make_positions(Role sender, std::uint64_t step, double time, OutFrame positions, OutFrame velocities,
                          std::optional<OutFrame> monitor) {
  OutMessage message = message_of(MessageType::positions, sender, step, time);
  message.frames.push_back(std::move(positions));
  message.frames.push_back(std::move(velocities));
  if (monitor) message.frames.push_back(std::move(*monitor));
  return message;
}

PositionsView parse_positions(const InMessage& message) {
  expect_sender(message, {Role::fe, Role::coupler});
  expect_frames(message, 2, 3);
  PositionsView view;
  view.positions = xyz_frame(message, 0);
  view.velocities = float64_frame(message, 1, view.positions.size());
  if (message.frames.size() == 3) {
    view.monitor = message.frames[2].float64();
    if (view.monitor.size() > max_monitor_values)
      schema_error(message, "monitor frame holds " + std::to_string(view.monitor.size()) + " values, at most " +
                                std::to_string(max_monitor_values) + " allowed");
  }
  return view;
}

OutMessage make_forces(Role sender, std::uint64_t step, double time, OutFrame forces) {
  OutMessage message = message_of(MessageType::forces, sender, step, time);
  message.frames.push_back(std::move(forces));
  return message;
}

ArrayView<double> parse_forces(const InMessage& message) {
  expect_sender(message, {Role::dem, Role::coupler});
  expect_frames(message, 1, 1);
  return xyz_frame(message, 0);
}

OutMessage make_stable_dt_update(Role sender, std::uint64_t step, double time, double stable_dt) {
  OutMessage message = message_of(MessageType::timestep_update, sender, step, time);
  message.frames.push_back(OutFrame::float64_copy(&stable_dt, 1));
  return message;
}

double parse_stable_dt_update(const InMessage& message) {
  expect_sender(message, {Role::fe, Role::dem});
  expect_frames(message, 1, 1);
  return positive(message, float64_frame(message, 0, 1)[0], "stable dt");
}

OutMessage make_dt_change(const DtChange& change, double time) {
  OutMessage message = message_of(MessageType::timestep_update, Role::coupler, change.effective_step, time);
  const std::int64_t counts[3] = {static_cast<std::int64_t>(change.effective_step),
                                  static_cast<std::int64_t>(change.n_steps), static_cast<std::int64_t>(change.subcycles)};
  message.frames.push_back(OutFrame::float64_copy(&change.dt, 1));
  message.frames.push_back(OutFrame::int64_copy(counts, 3));
  return message;
}

DtChange parse_dt_change(const InMessage& message) {
  expect_sender(message, {Role::coupler});
  expect_frames(message, 2, 2);
  DtChange change;
  change.dt = positive(message, float64_frame(message, 0, 1)[0], "dt");
  const auto counts = int64_frame(message, 1, 3);
  if (counts[0] < 0 || counts[1] < counts[0] || counts[2] < 1)
    schema_error(message, "effective step, n_steps, subcycles = " + std::to_string(counts[0]) + ", " +
                              std::to_string(counts[1]) + ", " + std::to_string(counts[2]));
  change.effective_step = static_cast<std::uint64_t>(counts[0]);
  change.n_steps = static_cast<std::uint64_t>(counts[1]);
  change.subcycles = static_cast<std::uint32_t>(counts[2]);
  return change;
}

OutMessage make_checkpoint_request(const CheckpointRequest& request, double time) {
  OutMessage message = message_of(MessageType::checkpoint, Role::coupler, request.step, time);
  message.frames.push_back(OutFrame::text(request.directory));
  return message;
}

CheckpointRequest parse_checkpoint_request(const InMessage& message) {
  expect_sender(message, {Role::coupler});
  expect_frames(message, 1, 1);
  CheckpointRequest request{message.header.step, std::string(message.frames[0].text())};
  if (request.step == 0 || request.directory.empty())
    schema_error(message, "a checkpoint of step " + std::to_string(request.step) + " into \"" + request.directory +
                              "\": expected a step > 0 and a directory");
  return request;
}

OutMessage make_checkpoint_written(Role sender, std::uint64_t step, double time, const CheckpointPart& part) {
  OutMessage message = message_of(MessageType::checkpoint_written, sender, step, time);
  std::string names;
  std::vector<std::int64_t> numbers;
  for (const CheckpointFile& file : part.files) {
    names += (names.empty() ? "" : "\n") + file.name;
    numbers.push_back(static_cast<std::int64_t>(file.bytes));
    numbers.push_back(static_cast<std::int64_t>(file.crc32));
  }
  message.frames.push_back(OutFrame::text(names));
  message.frames.push_back(OutFrame::int64_copy(numbers));
  return message;
}

CheckpointPart parse_checkpoint_written(const InMessage& message) {
  expect_sender(message, {Role::fe, Role::dem});
  expect_frames(message, 2, 2);
  std::vector<std::string> names;
  const std::string text(message.frames[0].text());
  for (std::size_t begin = 0; begin <= text.size();) {
    const std::size_t end = std::min(text.find('\n', begin), text.size());
    names.push_back(text.substr(begin, end - begin));
    begin = end + 1;
  }
  const auto numbers = message.frames[1].int64();
  if (numbers.size() != 2 * names.size())
    schema_error(message, std::to_string(names.size()) + " file names and " + std::to_string(numbers.size()) +
                              " numbers, expected 2 per file (bytes, crc32)");
  CheckpointPart part;
  for (std::size_t k = 0; k < names.size(); ++k) {
    const std::string& name = names[k];
    const std::int64_t bytes = numbers[2 * k], crc = numbers[2 * k + 1];
    // Bare file names: the coupler joins them to the checkpoint's directory.
    if (name.empty() || name.find('/') != std::string::npos || name == "." || name == ".." || bytes < 0 || crc < 0 ||
        crc > 0xffffffffLL)
      schema_error(message, "file \"" + name + "\" of " + std::to_string(bytes) + " bytes, crc " +
                                std::to_string(crc) + ": expected a file name without '/', bytes >= 0 and a "
                                "32-bit crc");
    part.files.push_back({name, static_cast<std::uint64_t>(bytes), static_cast<std::uint32_t>(crc)});
  }
  return part;
}

OutMessage make_text_message(MessageType type, Role sender, std::uint64_t step, double time, std::string text) {
  OutMessage message = message_of(type, sender, step, time);
  message.frames.push_back(OutFrame::text(std::move(text)));
  return message;
}

std::string parse_text(const InMessage& message) {
  expect_frames(message, 1, 1);
  return std::string(message.frames[0].text());
}

OutMessage make_signal(MessageType type, Role sender, std::uint64_t step, double time) {
  return message_of(type, sender, step, time);
}

void validate_schema(const InMessage& message) {
  switch (message.header.type) {
    case MessageType::hello: parse_hello(message); return;
    case MessageType::start: parse_start(message); return;
    case MessageType::positions: parse_positions(message); return;
    case MessageType::forces: parse_forces(message); return;
    case MessageType::timestep_update:
      if (message.header.sender == Role::coupler)
        parse_dt_change(message);
      else
        parse_stable_dt_update(message);
      return;
    case MessageType::error:
    case MessageType::stop: parse_text(message); return;
    case MessageType::ping:
    case MessageType::pong:
    case MessageType::done: expect_frames(message, 0, 0); return;
    case MessageType::checkpoint: parse_checkpoint_request(message); return;
    case MessageType::checkpoint_written: parse_checkpoint_written(message); return;
  }
}

}  // namespace fdcosim::protocol
