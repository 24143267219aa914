#include "fdcosim/coupler/checkpoint_store.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "fdcosim/common/durable_file.hpp"

namespace fdcosim::coupler {
namespace {

constexpr const char* kPartialSuffix = ".partial";
constexpr const char* kManifest = "manifest.json";

/// The step of a folder named step-NNNN (complete) or step-NNNN.partial.
bool parse_folder_step(const std::string& name, std::uint64_t& step, bool& partial) {
  if (name.rfind("step-", 0) != 0) return false;
  std::string digits = name.substr(5);
  partial = digits.size() > 8 && digits.compare(digits.size() - 8, 8, kPartialSuffix) == 0;
  if (partial) digits.resize(digits.size() - 8);
  if (digits.empty() || !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
    return false;
  step = std::stoull(digits);
  return true;
}

struct Listed {
  std::uint64_t step;
  bool partial;
  std::filesystem::path path;
};

std::vector<Listed> list_folders(const std::filesystem::path& root) {
  std::vector<Listed> folders;
  std::error_code error;
  if (!std::filesystem::is_directory(root, error)) return folders;
  for (const auto& entry : std::filesystem::directory_iterator(root)) {
    std::uint64_t step = 0;
    bool partial = false;
    if (entry.is_directory() && parse_folder_step(entry.path().filename().string(), step, partial))
      folders.push_back({step, partial, entry.path()});
  }
  std::sort(folders.begin(), folders.end(), [](const Listed& a, const Listed& b) { return a.step > b.step; });
  return folders;
}

nlohmann::ordered_json to_json(const CheckpointManifest& manifest) {
  nlohmann::ordered_json json;
  json["format"] = manifest.format;
  json["step"] = manifest.step;
  // The exact double: printed with 17 significant digits, read back the same.
  char time[32];
  std::snprintf(time, sizeof time, "%.17g", manifest.time);
  json["time"] = time;
  json["case_crc32"] = manifest.case_crc32;
  json["code_version"] = manifest.code_version;
  nlohmann::ordered_json parts = nlohmann::ordered_json::object();
  for (const auto& [name, files] : manifest.parts) {
    nlohmann::ordered_json list = nlohmann::ordered_json::array();
    for (const auto& file : files) list.push_back({{"name", file.name}, {"bytes", file.bytes}, {"crc32", file.crc32}});
    parts[name] = list;
  }
  json["parts"] = parts;
  return json;
}

}  // namespace

std::string checkpoint_folder_name(std::uint64_t step) {
  char name[32];
  std::snprintf(name, sizeof name, "step-%010llu", static_cast<unsigned long long>(step));
  return name;
}

CheckpointStore::CheckpointStore(std::filesystem::path root, unsigned keep) : root_(std::move(root)), keep_(keep) {}

std::filesystem::path CheckpointStore::begin(std::uint64_t step) {
  const std::filesystem::path folder = root_ / (checkpoint_folder_name(step) + kPartialSuffix);
  std::error_code error;
  std::filesystem::remove_all(folder, error);  // a leftover of a run killed while writing it
  std::filesystem::create_directories(folder, error);
  if (error) throw CheckpointError("cannot create the checkpoint folder " + folder.string() + ": " + error.message());
  return folder;
}

std::filesystem::path CheckpointStore::complete(const CheckpointManifest& manifest) {
  const std::filesystem::path partial = root_ / (checkpoint_folder_name(manifest.step) + kPartialSuffix);
  const std::filesystem::path folder = root_ / checkpoint_folder_name(manifest.step);
  common::write_file_atomically(partial / kManifest, to_json(manifest).dump(1) + "\n");
  std::error_code error;
  std::filesystem::remove_all(folder, error);
  std::filesystem::rename(partial, folder, error);
  if (error)
    throw CheckpointError("cannot rename the checkpoint folder " + partial.string() + " to " + folder.string() + ": " +
                          error.message());
  common::sync_directory(root_);
  const std::vector<std::filesystem::path> complete = complete_checkpoints(root_);
  for (std::size_t k = keep_; k < complete.size(); ++k) std::filesystem::remove_all(complete[k], error);
  return folder;
}

std::vector<std::filesystem::path> complete_checkpoints(const std::filesystem::path& root) {
  std::vector<std::filesystem::path> complete;
  for (const Listed& folder : list_folders(root))
    if (!folder.partial) complete.push_back(folder.path);
  return complete;
}

CheckpointManifest read_checkpoint_manifest(const std::filesystem::path& folder) {
  const std::filesystem::path path = folder / kManifest;
  std::ifstream in(path);
  if (!in) throw CheckpointError(path.string() + ": missing or unreadable");
  CheckpointManifest manifest;
  try {
    const nlohmann::json json = nlohmann::json::parse(in);
    manifest.format = json.at("format").get<int>();
    if (manifest.format != checkpoint_format)
      throw CheckpointFormatError(path.string() + ": checkpoint format " + std::to_string(manifest.format) +
                            ", this fdcosim reads format " + std::to_string(checkpoint_format) +
                            " only (it was written by fdcosim " + json.value("code_version", std::string("?")) + ")");
    manifest.step = json.at("step").get<std::uint64_t>();
    manifest.time = std::stod(json.at("time").get<std::string>());
    manifest.case_crc32 = json.at("case_crc32").get<std::uint32_t>();
    manifest.code_version = json.at("code_version").get<std::string>();
    for (const auto& [name, files] : json.at("parts").items())
      for (const auto& file : files)
        manifest.parts[name].push_back({file.at("name").get<std::string>(), file.at("bytes").get<std::uint64_t>(),
                                        file.at("crc32").get<std::uint32_t>()});
  } catch (const nlohmann::json::exception& error) {
    throw CheckpointError(path.string() + ": not a checkpoint manifest (" + error.what() + ")");
  }
  return manifest;
}

std::string verify_checkpoint(const std::filesystem::path& folder, const CheckpointManifest& manifest) {
  for (const char* part : {"coupler", "fe", "dem"})
    if (!manifest.parts.count(part) || manifest.parts.at(part).empty())
      return std::string("the manifest lists no ") + part + " part";
  for (const auto& [part, files] : manifest.parts)
    for (const protocol::CheckpointFile& file : files) {
      const std::filesystem::path path = folder / file.name;
      std::error_code error;
      const std::uintmax_t bytes = std::filesystem::file_size(path, error);
      if (error) return file.name + " is missing";
      if (bytes != file.bytes)
        return file.name + " has " + std::to_string(bytes) + " bytes, the manifest " + std::to_string(file.bytes) +
               " (truncated?)";
      try {
        const std::uint32_t crc = common::file_crc32(path);
        if (crc != file.crc32) {
          std::ostringstream message;
          message << file.name << " fails its checksum (CRC-32 " << std::hex << crc << ", the manifest " << file.crc32
                  << ": the file is damaged)";
          return message.str();
        }
      } catch (const common::DurableFileError& failure) {
        return failure.what();
      }
    }
  return {};
}

ResumePoint find_resume_point(const std::filesystem::path& root) {
  ResumePoint point;
  for (const std::filesystem::path& folder : complete_checkpoints(root)) {
    CheckpointManifest manifest;
    try {
      manifest = read_checkpoint_manifest(folder);
    } catch (const CheckpointFormatError&) {
      // Refused outright: the folder is whole, only this fdcosim cannot read
      // it, and an older checkpoint would silently lose the work after it.
      throw;
    } catch (const CheckpointError& error) {
      point.skipped.push_back(folder.filename().string() + ": " + error.what());
      continue;
    }
    if (const std::string problem = verify_checkpoint(folder, manifest); !problem.empty()) {
      point.skipped.push_back(folder.filename().string() + ": " + problem);
      continue;
    }
    point.folder = folder;
    point.manifest = std::move(manifest);
    return point;
  }
  std::string message = "no complete checkpoint to resume from in " + root.string();
  for (const std::string& skipped : point.skipped) message += "; " + skipped;
  if (point.skipped.empty())
    message += " (a run writes checkpoints when its case has [checkpoint] every_steps or every_seconds)";
  throw CheckpointError(message);
}

void remove_checkpoints_after(const std::filesystem::path& root, std::uint64_t step) {
  std::error_code error;
  for (const Listed& folder : list_folders(root))
    if (folder.step > step || folder.partial) std::filesystem::remove_all(folder.path, error);
}

}  // namespace fdcosim::coupler
