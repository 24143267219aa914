#include "fdcosim/launcher/stage_cache.hpp"

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <stdexcept>

namespace fdcosim::launcher {

namespace fs = std::filesystem;

namespace {

class Fnv1a64 {
 public:
  void add(const void* data, std::size_t size) {
    const auto* bytes = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < size; ++i) {
      hash_ ^= bytes[i];
      hash_ *= 0x100000001b3ULL;
    }
  }
  // Length-prefixed, so ("ab","c") and ("a","bc") differ.
  void add_field(const std::string& text) {
    const std::uint64_t size = text.size();
    add(&size, sizeof size);
    add(text.data(), text.size());
  }
  std::string hex() const {
    static const char digits[] = "0123456789abcdef";
    std::string out(16, '0');
    for (int i = 0; i < 16; ++i) out[15 - i] = digits[(hash_ >> (4 * i)) & 0xF];
    return out;
  }

 private:
  std::uint64_t hash_ = 0xcbf29ce484222325ULL;
};

std::string read_bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("stage cache: cannot read input file " + file.string());
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace

std::string stage_key(const StageInputs& inputs) {
  Fnv1a64 hash;
  hash.add_field(inputs.stage);
  hash.add_field(inputs.producer);
  hash.add_field(inputs.stage_version);
  for (const auto& text : inputs.texts) hash.add_field(text);
  for (const auto& file : inputs.files) hash.add_field(read_bytes(file));
  return hash.hex();
}

StageCache::StageCache(fs::path root) : root_(std::move(root)) {}

fs::path StageCache::default_root() {
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg) return fs::path(xdg) / "fdcosim" / "stages";
  if (const char* home = std::getenv("HOME"); home && *home) return fs::path(home) / ".cache" / "fdcosim" / "stages";
  return fs::temp_directory_path() / "fdcosim-stages";
}

fs::path StageCache::final_path(const std::string& stage, const std::string& key) const {
  return root_ / (stage + "-" + key);
}

std::optional<fs::path> StageCache::find(const std::string& stage, const std::string& key) const {
  const fs::path path = final_path(stage, key);
  if (fs::is_directory(path) && fs::is_regular_file(path / "manifest.txt")) return path;
  return std::nullopt;
}

fs::path StageCache::begin(const std::string& stage, const std::string& key) const {
  fs::path partial = final_path(stage, key);
  partial += ".partial";
  fs::remove_all(partial);
  fs::create_directories(partial);
  return partial;
}

fs::path StageCache::commit(const std::string& stage, const std::string& key, const StageInputs& inputs) const {
  fs::path partial = final_path(stage, key);
  partial += ".partial";
  {
    std::ofstream manifest(partial / "manifest.txt");
    manifest << "stage " << stage << "\nkey " << key << "\nproducer " << inputs.producer
             << "\nstage_version " << inputs.stage_version << "\n";
    for (const auto& file : inputs.files) manifest << "input_file " << file.string() << "\n";
    if (!manifest) throw std::runtime_error("stage cache: cannot write " + (partial / "manifest.txt").string());
  }
  const fs::path done = final_path(stage, key);
  fs::remove_all(done);
  fs::rename(partial, done);
  return done;
}

}  // namespace fdcosim::launcher
