#include "fdcosim/dem/io/particle_io.hpp"

#include "fdcosim/dem/io/hdf5_file.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <unordered_map>
#include <vector>

namespace fdcosim::dem {

namespace {

// Splits a data line at commas and blanks (CSV or YADE's blank-separated text).
std::vector<std::string> split_fields(const std::string& line) {
  std::vector<std::string> fields;
  std::string current;
  for (char c : line) {
    if (c == ',' || c == ' ' || c == '\t' || c == '\r') {
      if (!current.empty()) fields.push_back(current);
      current.clear();
    } else {
      current.push_back(c);
    }
  }
  if (!current.empty()) fields.push_back(current);
  return fields;
}

bool parse_number(const std::string& text, double& value) {
  errno = 0;
  char* end = nullptr;
  value = std::strtod(text.c_str(), &end);
  return end != text.c_str() && *end == '\0' && errno == 0 && std::isfinite(value);
}

// `# box X0 Y0 Z0 X1 Y1 Z1 [anything]` -> the box.
std::optional<Box> parse_box_comment(const std::string& line) {
  std::istringstream words(line.substr(1));
  std::string keyword;
  if (!(words >> keyword) || keyword != "box") return std::nullopt;
  Box box;
  for (double& value : box.lower) {
    if (!(words >> value)) return std::nullopt;
  }
  for (double& value : box.upper) {
    if (!(words >> value)) return std::nullopt;
  }
  return box;
}

}  // namespace

namespace {

// The first pair of spheres (i < j) overlapping by more than
// kMaxImportedOverlap of the smaller radius, by a cell grid of the largest
// diameter (each pair is seen from the cell of its lower-indexed sphere).
struct DeepOverlap {
  std::size_t first, second;  // sphere indices, first < second
  double overlap;             // m
};

std::optional<DeepOverlap> deep_overlap(const Packing& packing) {
  const std::size_t n = packing.size();
  if (n < 2) return std::nullopt;
  const double cell = 2.0 * *std::max_element(packing.radii.begin(), packing.radii.end());
  std::unordered_map<std::int64_t, std::vector<std::size_t>> cells;
  const auto key = [](std::int64_t x, std::int64_t y, std::int64_t z) {
    return (x * 73856093) ^ (y * 19349663) ^ (z * 83492791);
  };
  std::vector<std::array<std::int64_t, 3>> index(n);
  for (std::size_t i = 0; i < n; ++i) {
    for (int c = 0; c < 3; ++c) index[i][c] = static_cast<std::int64_t>(std::floor(packing.positions[i][c] / cell));
    cells[key(index[i][0], index[i][1], index[i][2])].push_back(i);
  }
  std::optional<DeepOverlap> found;
  for (std::size_t i = 0; i < n; ++i)
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = cells.find(key(index[i][0] + dx, index[i][1] + dy, index[i][2] + dz));
          if (it == cells.end()) continue;
          for (std::size_t j : it->second) {
            if (j <= i) continue;
            double d2 = 0.0;
            for (int c = 0; c < 3; ++c) d2 += std::pow(packing.positions[i][c] - packing.positions[j][c], 2);
            const double smaller = std::min(packing.radii[i], packing.radii[j]);
            const double overlap = packing.radii[i] + packing.radii[j] - std::sqrt(d2);
            if (overlap > kMaxImportedOverlap * smaller &&
                (!found || std::array{i, j} < std::array{found->first, found->second}))
              found = DeepOverlap{i, j, overlap};
          }
        }
  return found;
}

}  // namespace

Packing read_packing_text(const std::filesystem::path& path) {
  std::ifstream input(path);
  if (!input) throw PackingFileError(path.string() + ": cannot open packing file");
  Packing packing;
  std::vector<std::size_t> line_of;  // the file's line of each sphere
  std::string line;
  std::size_t line_number = 0;
  while (std::getline(input, line)) {
    ++line_number;
    const std::size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos) continue;
    if (line[first] == '#') {
      if (!packing.box && packing.size() == 0) packing.box = parse_box_comment(line.substr(first));
      continue;
    }
    const std::vector<std::string> fields = split_fields(line);
    const auto where = [&] { return path.string() + ":" + std::to_string(line_number) + ": "; };
    if (fields.size() < 4) {
      throw PackingFileError(where() + "expected x,y,z,r, found " + std::to_string(fields.size()) +
                             " values in '" + line + "'");
    }
    std::array<double, 4> values{};
    for (int k = 0; k < 4; ++k) {
      if (!parse_number(fields[k], values[k])) {
        throw PackingFileError(where() + "'" + fields[k] + "' is not a finite number");
      }
    }
    if (!(values[3] > 0.0)) {
      throw PackingFileError(where() + "radius " + fields[3] + " must be > 0");
    }
    packing.add({values[0], values[1], values[2]}, values[3]);
    line_of.push_back(line_number);
  }
  if (packing.size() == 0) throw PackingFileError(path.string() + ": no spheres in packing file");
  if (const auto deep = deep_overlap(packing)) {
    const auto [i, j, overlap] = *deep;
    const bool same_centre = packing.positions[i] == packing.positions[j];
    std::ostringstream message;
    message << path.string() << ":" << line_of[j] << ": the sphere there overlaps the sphere of line " << line_of[i]
            << " by " << overlap << " m, " << 100.0 * overlap / std::min(packing.radii[i], packing.radii[j])
            << " % of the smaller radius (at most " << 100.0 * kMaxImportedOverlap
            << " % is a contact; more is one grain counted twice" << (same_centre ? ", here at the same centre" : "")
            << ")";
    throw PackingFileError(message.str());
  }
  return packing;
}

void write_packing_csv(const Packing& packing, const std::filesystem::path& path) {
  std::ofstream output(path);
  if (!output) throw PackingFileError(path.string() + ": cannot write packing file");
  output << std::setprecision(17);
  if (packing.box) {
    const Box& b = *packing.box;
    output << "# box " << b.lower[0] << ' ' << b.lower[1] << ' ' << b.lower[2] << ' ' << b.upper[0]
           << ' ' << b.upper[1] << ' ' << b.upper[2] << '\n';
  }
  output << "# x,y,z,r (m)\n";
  for (std::size_t i = 0; i < packing.size(); ++i) {
    const auto& p = packing.positions[i];
    output << p[0] << ',' << p[1] << ',' << p[2] << ',' << packing.radii[i] << '\n';
  }
  if (!output) throw PackingFileError(path.string() + ": write failed");
}

void save_packing(const Packing& packing, const std::filesystem::path& path) {
  Hdf5File file(path, Hdf5File::Mode::create);
  file.ensure_group("/packing");
  std::vector<double> positions;
  positions.reserve(3 * packing.size());
  for (const auto& p : packing.positions) positions.insert(positions.end(), p.begin(), p.end());
  file.write("/packing/positions", positions, 3);
  file.write("/packing/radii", packing.radii);
  if (packing.box) {
    file.write("/packing/box_lower",
               std::vector<double>(packing.box->lower.begin(), packing.box->lower.end()));
    file.write("/packing/box_upper",
               std::vector<double>(packing.box->upper.begin(), packing.box->upper.end()));
  }
  if (!packing.top_membrane_offsets.empty()) file.write("/packing/top_membrane_offsets", packing.top_membrane_offsets);
}

Packing load_packing(const std::filesystem::path& path) {
  Hdf5File file(path, Hdf5File::Mode::read);
  Packing packing;
  const std::vector<double> positions = file.read_doubles("/packing/positions");
  packing.radii = file.read_doubles("/packing/radii");
  if (positions.size() != 3 * packing.radii.size()) {
    throw PackingFileError(path.string() + ": /packing/positions holds " +
                           std::to_string(positions.size()) + " values for " +
                           std::to_string(packing.radii.size()) + " radii");
  }
  packing.positions.resize(packing.radii.size());
  for (std::size_t i = 0; i < packing.radii.size(); ++i) {
    packing.positions[i] = {positions[3 * i], positions[3 * i + 1], positions[3 * i + 2]};
  }
  if (file.exists("/packing/box_lower")) {
    const std::vector<double> lower = file.read_doubles("/packing/box_lower");
    const std::vector<double> upper = file.read_doubles("/packing/box_upper");
    if (lower.size() != 3 || upper.size() != 3) {
      throw PackingFileError(path.string() + ": box corners must have 3 values");
    }
    packing.box = Box{{lower[0], lower[1], lower[2]}, {upper[0], upper[1], upper[2]}};
  }
  if (file.exists("/packing/top_membrane_offsets")) {
    packing.top_membrane_offsets = file.read_doubles("/packing/top_membrane_offsets");
  }
  return packing;
}

Packing read_packing(const std::filesystem::path& path) {
  const std::string extension = path.extension().string();
  if (extension == ".h5" || extension == ".hdf5") return load_packing(path);
  return read_packing_text(path);
}

}  // namespace fdcosim::dem
