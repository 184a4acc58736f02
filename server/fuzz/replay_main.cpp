// Replays fuzz inputs through LLVMFuzzerTestOneInput with any compiler (no libFuzzer needed):
// every file named on the command line or found in a directory named there, plus, for each
// *.jsonl golden transcript, each "send" line on its own and the whole file at once.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

int run(const std::string& bytes) {
  return LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
}

std::string read(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

}  // namespace

int main(int argc, char** argv) {
  std::size_t inputs = 0;
  std::vector<std::filesystem::path> files;
  for (int k = 1; k < argc; ++k) {
    const std::filesystem::path p(argv[k]);
    if (std::filesystem::is_directory(p)) {
      for (const auto& e : std::filesystem::recursive_directory_iterator(p)) {
        if (e.is_regular_file()) files.push_back(e.path());
      }
    } else {
      files.push_back(p);
    }
  }
  for (const auto& f : files) {
    const std::string bytes = read(f);
    run(bytes);
    ++inputs;
    if (f.extension() != ".jsonl") continue;
    std::istringstream lines(bytes);
    std::string line;
    while (std::getline(lines, line)) {
      if (line.empty()) continue;
      const nlohmann::json g = nlohmann::json::parse(line);
      const std::string send = g.at("send").is_string() ? g.at("send").get<std::string>() : g.at("send").dump();
      for (const char first : {'\x00', '\x07', '\x41'}) {  // chunkings; with and without auth
        run(std::string(1, first) + "\n" + send + "\n");
        ++inputs;
      }
    }
  }
  std::cout << "replayed " << inputs << " inputs from " << files.size() << " files" << std::endl;
  return inputs > 0 ? 0 : 1;
}
