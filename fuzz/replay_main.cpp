// Replays a fuzz corpus through the targets without libFuzzer (ctest: fuzz.replay.*):
//   dembond_fuzz_replay scenario|packing FILE_OR_FOLDER...
// Each file is one input; a finding aborts (and the sanitizer build reports memory errors).
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "targets.hpp"

int main(int argc, char** argv) {
    if (argc < 3 || (std::strcmp(argv[1], "scenario") != 0 && std::strcmp(argv[1], "packing") != 0)) {
        std::fprintf(stderr, "usage: %s scenario|packing FILE_OR_FOLDER...\n", argv[0]);
        return 2;
    }
    const bool scenario = std::strcmp(argv[1], "scenario") == 0;
    std::vector<std::filesystem::path> files;
    for (int k = 2; k < argc; ++k) {
        if (std::filesystem::is_directory(argv[k])) {
            for (const auto& e : std::filesystem::directory_iterator(argv[k]))
                if (e.is_regular_file()) files.push_back(e.path());
        } else {
            files.emplace_back(argv[k]);
        }
    }
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
        std::ifstream in(f, std::ios::binary);
        const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        std::fprintf(stderr, "%s\n", f.c_str());
        const auto* data = reinterpret_cast<const std::uint8_t*>(bytes.data());
        if (scenario) dembond::fuzz::scenario(data, bytes.size());
        else dembond::fuzz::packing(data, bytes.size());
    }
    std::printf("%zu inputs replayed, no finding\n", files.size());
    return files.empty() ? 1 : 0;
}
