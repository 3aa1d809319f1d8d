#include "scenario/input_files.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>

#include "dembond/scenario.hpp"

namespace dembond::input {

namespace fs = std::filesystem;

std::string not_a_regular_file(const fs::path& path) {
    std::error_code ec;
    const fs::file_status st = fs::status(path, ec);
    switch (st.type()) {
        case fs::file_type::regular: return {};
        case fs::file_type::not_found: return "not found";
        case fs::file_type::directory: return "a directory, not a file";
        case fs::file_type::fifo: return "a FIFO (named pipe), not a regular file";
        case fs::file_type::character: return "a character device, not a regular file";
        case fs::file_type::block: return "a block device, not a regular file";
        case fs::file_type::socket: return "a socket, not a regular file";
        default: return ec ? "cannot be read: " + ec.message() : std::string("not a regular file");
    }
}

std::string read_regular_file(const fs::path& path, std::size_t max_bytes) {
    const std::string name = path.string();
    if (const std::string why = not_a_regular_file(path); !why.empty()) throw ScenarioError(name, 0, "", why);
    std::error_code ec;
    const auto size = fs::file_size(path, ec);
    if (!ec && size > max_bytes)
        throw ScenarioError(name, 0, "", fmt::format("{} bytes: larger than the {} bytes a scenario file may have", size, max_bytes));
    std::ifstream in(path, std::ios::binary);
    if (!in) throw ScenarioError(name, 0, "", fmt::format("cannot open: {}", std::strerror(errno)));
    std::string text;
    char chunk[65536];
    while (text.size() <= max_bytes && in.read(chunk, sizeof chunk).gcount() > 0)
        text.append(chunk, static_cast<std::size_t>(in.gcount()));
    if (in.bad()) throw ScenarioError(name, 0, "", fmt::format("cannot read: {}", std::strerror(errno)));
    if (text.size() > max_bytes)
        throw ScenarioError(name, 0, "", fmt::format("larger than the {} bytes a scenario file may have", max_bytes));
    return text;
}

void require_utf8(std::string_view text, const std::string& file) {
    const auto* s = reinterpret_cast<const unsigned char*>(text.data());
    const std::size_t n = text.size();
    std::size_t k = 0;
    while (k < n) {
        const unsigned char c = s[k];
        std::size_t len = 0;
        std::uint32_t cp = 0, min = 0;
        if (c < 0x80) { ++k; continue; }
        if ((c & 0xE0) == 0xC0) { len = 2; cp = c & 0x1F; min = 0x80; }
        else if ((c & 0xF0) == 0xE0) { len = 3; cp = c & 0x0F; min = 0x800; }
        else if ((c & 0xF8) == 0xF0) { len = 4; cp = c & 0x07; min = 0x10000; }
        bool ok = len > 0 && k + len <= n;
        for (std::size_t q = 1; ok && q < len; ++q) {
            ok = (s[k + q] & 0xC0) == 0x80;
            cp = (cp << 6) | (s[k + q] & 0x3F);
        }
        ok = ok && cp >= min && cp <= 0x10FFFF && !(cp >= 0xD800 && cp <= 0xDFFF);
        if (!ok) {
            int line = 1;
            std::size_t line_start = 0;
            for (std::size_t q = 0; q < k; ++q)
                if (s[q] == '\n') ++line, line_start = q + 1;
            throw ScenarioError(file, line, "",
                                fmt::format("not valid UTF-8: byte 0x{:02X} at column {} (save the file as UTF-8)", c,
                                            k - line_start + 1));
        }
        k += len;
    }
}

bool LineReader::next(std::string& line) {
    line.clear();
    std::streambuf* buf = in_.rdbuf();
    for (;;) {
        const int c = buf ? buf->sbumpc() : std::char_traits<char>::eof();
        if (c == std::char_traits<char>::eof()) {
            if (line.empty()) return false;
            ++line_;
            return true;
        }
        if (c == '\n') {
            ++line_;
            return true;
        }
        if (line.size() == max_)
            throw ScenarioError(file_, line_ + 1, "",
                                fmt::format("a line longer than {} bytes: not a packing file (CSV with columns x, y, r)", max_));
        line.push_back(static_cast<char>(c));
    }
}

std::uint64_t machine_memory() {
    const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
    std::uint64_t bytes = pages > 0 && page > 0 ? static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page)
                                                : UINT64_MAX;
    for (const char* limit : {"/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"}) {
        std::ifstream in(limit);
        std::uint64_t v = 0;
        if (in >> v && v > 0) bytes = std::min(bytes, v);  // "max" reads as no number
    }
    return bytes;
}

std::uint64_t estimated_set_up_memory(std::uint64_t disks, bool bonded) {
    // measured peaks of `dembond check` at a million disks (docs/performance.md): about 200
    // bytes per disk unbonded, 700 with three bonds per disk
    return disks * (bonded ? 700u : 200u) + (16u << 20);
}

}  // namespace dembond::input
