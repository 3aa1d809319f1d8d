#include "targets.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "dembond/generate.hpp"
#include "dembond/scenario.hpp"
#include "dembond/world.hpp"

namespace dembond::fuzz {

namespace {

namespace fs = std::filesystem;

/// A folder of this process's own for the input files (removed at exit).
const fs::path& work_dir() {
    static const fs::path dir = [] {
        const fs::path base = fs::exists("/dev/shm") ? fs::path("/dev/shm") : fs::temp_directory_path();
        std::string tmpl = (base / "dembond-fuzz-XXXXXX").string();
        if (!::mkdtemp(tmpl.data())) std::abort();
        std::atexit([] {
            std::error_code ec;
            fs::remove_all(work_dir(), ec);
        });
        return fs::path(tmpl);
    }();
    return dir;
}

fs::path write_input(const char* name, const std::uint8_t* data, std::size_t size) {
    const fs::path p = work_dir() / name;
    std::FILE* f = std::fopen(p.c_str(), "wb");
    if (!f || std::fwrite(data, 1, size, f) != size || std::fclose(f) != 0) std::abort();
    return p;
}

[[noreturn]] void finding(const char* what, const char* message) {
    std::fprintf(stderr, "fuzz finding: %s: %s\n", what, message);
    std::abort();
}

}  // namespace

int scenario(const std::uint8_t* data, std::size_t size) {
    // after a line "%%", the rest are --set lines, one per line
    const std::string bytes(reinterpret_cast<const char*>(data), size);
    const std::size_t split = bytes.find("\n%%\n");
    const std::string text = bytes.substr(0, split);
    std::vector<std::string> overrides;
    if (split != std::string::npos)
        for (std::size_t at = split + 4; at <= bytes.size();) {
            const std::size_t end = std::min(bytes.find('\n', at), bytes.size());
            overrides.push_back(bytes.substr(at, end - at));
            at = end + 1;
        }
    const fs::path file = write_input("scenario.toml", reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
    try {
        const Scenario s = load_scenario(file, overrides);
        (void)s;
    } catch (const ScenarioError&) {  // the reader's one way to refuse
    } catch (const std::exception& e) {
        finding("load_scenario threw another exception than ScenarioError", e.what());
    }
    return 0;
}

int packing(const std::uint8_t* data, std::size_t size) {
    const fs::path file = write_input("packing.csv", data, size);
    PackingSpec spec;
    spec.kind = PackingSpec::Kind::file;
    spec.file = file;
    spec.periodic = size % 2 == 0;  // both kinds of cell
    World world;
    try {
        generate_from_file(world, spec, 2650.0);
    } catch (const ScenarioError&) {
    } catch (const std::exception& e) {
        finding("generate_from_file threw another exception than ScenarioError", e.what());
    }
    return 0;
}

}  // namespace dembond::fuzz
