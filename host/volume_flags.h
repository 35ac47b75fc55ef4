// The command-line flags that belong to one volume, and the split of a `kdswap render`
// command line into the volumes it names. `--volume` may be repeated: the per-volume flags
// (the transfer function, the raw layout, and every row of the parameter table,
// src/volume_parameters.h) that follow the second or a later `--volume` apply to that volume;
// those before it, to the first. Every other flag is the scene's, wherever it stands.
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace kdswap {
struct RawLayout;
struct VolumeOptions;
}  // namespace kdswap

namespace kdswap::host {

// The per-volume flags: --tf and the parameter table's, registered on a (sub)command, applied
// after parsing to the volume they came with.
class VolumeFlags {
  public:
    explicit VolumeFlags(CLI::App* app);
    // Applies the flags the user gave (and only those). `what` prefixes messages ("volume 2: ")
    // for a volume after the first. Throws kdswap::Error.
    void apply(const CLI::App* app, VolumeOptions& volume, const std::string& what) const;

  private:
    std::string tf_;
    // One entry a row of the table: the text of a flag given once, the texts of a repeatable
    // one, whether a switch was given.
    std::vector<std::string> text_;
    std::vector<std::vector<std::string>> texts_;
    std::unique_ptr<bool[]> given_;
};

// The raw-layout flags (--raw-dims and the ones that need it) of render and info.
struct RawFlags {
    explicit RawFlags(CLI::App* app);
    // The layout, or false when --raw-dims was not given (the others then refused).
    bool apply(const CLI::App* app, RawLayout& layout) const;

    std::string dims, type = "u8", spacing = "1,1,1", endian = "little";
    long long skip = 0;
    int components = 1;
};

// `args` (the words after `render`) split into the scene's words and those of the first
// volume (returned first, in order), then one list per later volume, each starting with its
// "--volume" word(s).
std::vector<std::vector<std::string>> splitVolumes(const std::vector<std::string>& args);

}  // namespace kdswap::host
