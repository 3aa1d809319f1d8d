// Exact checkpoint and restart (docs/reliability.md, "Checkpoint and restart").
//
// `[output] checkpoint_every = N` keeps the latest checkpoint in the run folder as
// `checkpoint.bin`, replaced atomically (temporary file, fsync, rename, fsync of the folder);
// `dembond run FILE --resume DIR` continues from it. A checkpoint holds every bit the rest of
// the run depends on (the World, the Simulation's servo memories and neighbour-list
// reference, the run layer's stage, stop conditions, samplers and output cursors), so that a
// run killed at any moment and resumed writes the same bytes as one never interrupted.
//
// The file: a header (magic, format version, dembond version, the scenario's fingerprint,
// payload length, payload checksum), then the payload: named sections, each a byte string
// written by a CheckpointWriter. Numbers are stored as their bits (little-endian).
#pragma once

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "dembond/vec2.hpp"

namespace dembond {

struct Scenario;
struct World;

/// A checkpoint that cannot be used: missing parts, another format or scenario, corrupt.
struct CheckpointError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

/// 2: the pairs' rolling moments and the disk material's rolling resistance (docs/rolling-resistance.md)
/// 3: the broken cement faces (World::faces) and the bond materials' face_friction (docs/cement-face.md)
/// 4: the Trent cement's crack_friction (docs/bond-model.md §3)
inline constexpr std::uint32_t kCheckpointFormat = 4;
inline constexpr char kCheckpointMagic[8] = {'D', 'E', 'M', 'B', 'C', 'K', 'P', 'T'};
inline constexpr const char* kCheckpointFile = "checkpoint.bin";

/// Appends values to a byte string.
class CheckpointWriter {
public:
    template <class T>
        requires std::is_arithmetic_v<T> || std::is_enum_v<T>
    void put(T v) {
        char b[sizeof(T)];
        std::memcpy(b, &v, sizeof(T));
        data_.append(b, sizeof(T));
    }
    void put(Vec2 v) { put(v.x); put(v.y); }
    void put(const Mat2& m) { put(m.xx); put(m.xy); put(m.yx); put(m.yy); }
    void put(const std::string& s) {
        put(static_cast<std::uint64_t>(s.size()));
        data_.append(s);
    }
    template <class T>
    void put(const std::vector<T>& v) {
        put(static_cast<std::uint64_t>(v.size()));
        if constexpr (std::is_arithmetic_v<T> || std::is_same_v<T, Vec2>) {
            static_assert(std::is_trivially_copyable_v<T>);
            if (!v.empty()) data_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
        } else {
            for (const T& x : v) put(x);
        }
    }
    const std::string& data() const { return data_; }

private:
    std::string data_;
};

/// Reads back what a CheckpointWriter wrote; throws CheckpointError past the end.
class CheckpointReader {
public:
    CheckpointReader(std::string data, std::string what) : data_(std::move(data)), what_(std::move(what)) {}
    template <class T>
        requires std::is_arithmetic_v<T> || std::is_enum_v<T>
    void get(T& v) {
        need(sizeof(T));
        std::memcpy(&v, data_.data() + pos_, sizeof(T));
        pos_ += sizeof(T);
    }
    void get(Vec2& v) { get(v.x); get(v.y); }
    void get(Mat2& m) { get(m.xx); get(m.xy); get(m.yx); get(m.yy); }
    void get(std::string& s) {
        const std::size_t n = size();
        need(n);
        s.assign(data_, pos_, n);
        pos_ += n;
    }
    template <class T>
    void get(std::vector<T>& v) {
        const std::size_t n = size();
        if constexpr (std::is_arithmetic_v<T> || std::is_same_v<T, Vec2>) {
            need(n * sizeof(T));
            v.resize(n);
            if (n > 0) std::memcpy(static_cast<void*>(v.data()), data_.data() + pos_, n * sizeof(T));
            pos_ += n * sizeof(T);
        } else {
            v.clear();
            v.resize(n);
            for (T& x : v) get(x);
        }
    }
    template <class T>
    T get() {
        T v{};
        get(v);
        return v;
    }
    /// Throws unless every byte was read (a section of another layout).
    void finish() const;

private:
    std::size_t size() {
        std::uint64_t n = 0;
        get(n);
        if (n > data_.size() - pos_) fail();
        return static_cast<std::size_t>(n);
    }
    void need(std::size_t n) const {
        if (n > data_.size() - pos_) fail();
    }
    [[noreturn]] void fail() const;
    std::string data_;
    std::string what_;
    std::size_t pos_ = 0;
};

/// The named sections of one checkpoint.
class Checkpoint {
public:
    CheckpointWriter& section(const std::string& name) { return out_[name]; }
    /// The section's reader; throws CheckpointError if the checkpoint has none of that name.
    CheckpointReader read(const std::string& name) const;
    bool has(const std::string& name) const { return in_.count(name) > 0; }

    /// The file's bytes: header and payload (docs/reliability.md).
    std::string encode(std::uint64_t scenario_fingerprint) const;
    /// Parses and checks a file's bytes; `file` names it in errors.
    static Checkpoint decode(const std::string& bytes, std::uint64_t scenario_fingerprint, const std::string& file);

private:
    std::map<std::string, CheckpointWriter> out_;
    std::map<std::string, std::string> in_;
};

/// The dembond version a checkpoint records (and must match to be resumed).
const char* dembond_version();

/// A hash of the scenario as read (the merged tables of the file, its `extends` and the
/// --set lines) and of its packing file's bytes: a checkpoint resumes only the same scenario.
std::uint64_t scenario_fingerprint(const Scenario& scenario);

/// DIR/checkpoint.bin replaced atomically: DIR/checkpoint.bin.tmp written, flushed and
/// fsynced, renamed over the old one, and the folder fsynced. Throws std::runtime_error.
void write_checkpoint(const std::filesystem::path& dir, const Checkpoint& checkpoint, std::uint64_t fingerprint);
/// Reads DIR/checkpoint.bin; false if there is none. Throws CheckpointError if it is of
/// another format, dembond version or scenario, or corrupt.
bool read_checkpoint(const std::filesystem::path& dir, std::uint64_t fingerprint, Checkpoint& out);

/// The whole World, every array and counter (include/dembond/world.hpp).
void save_world(CheckpointWriter& out, const World& world);
void load_world(CheckpointReader& in, World& world);

}  // namespace dembond
