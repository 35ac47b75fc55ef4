// Scene JSON (host/options.cpp): every field parsed and validated as `render --scene` does.
#include "host/options.h"
#include "host/scene_file.h"
#include "src/log.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string path = kdswap::fuzz::writeInput("scene.json", data, size);
    try {
        kdswap::host::RenderOptions options;
        kdswap::host::applySceneFile(path, options);
        options.out = kdswap::fuzz::scratchDir() + "/out.png";
        kdswap::host::validateOptions(options);
    } catch (const kdswap::Error&) {
    }
    return 0;
}
